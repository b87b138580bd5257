"""Notebook 08's checks: reference solutions pass, wrong answers get specific hints, garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb08
from ikcourse.trajectory import cubic_coefficients

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0], []]


def reference_cubic():
    c = nb08.CUBIC
    q0, qf, T, v0, vf = c["q0"], c["qf"], c["T"], c["v0"], c["vf"]
    return (q0, v0, 3 * (qf - q0) / T**2 - (2 * v0 + vf) / T, -2 * (qf - q0) / T**3 + (v0 + vf) / T**2)


def test_exercise_1_cubic():
    assert nb08.check_cubic(reference_cubic()).correct
    c = nb08.CUBIC
    t1 = nb08.check_cubic(cubic_coefficients(c["q0"], c["qf"], 1.0, c["v0"], c["vf"]))
    assert t1.status == "incorrect" and "T = 1" in t1.message
    rest = nb08.check_cubic(cubic_coefficients(c["q0"], c["qf"], c["T"]))
    assert rest.status == "incorrect" and "0.4" in rest.message
    other = nb08.check_cubic((0.0, 0.0, 0.0, 0.0))
    assert other.status == "incorrect" and "q(0)" in other.message and "q(T)" in other.message


def test_exercise_2_singular_s():
    assert nb08.check_singular_s(0.375).correct
    assert nb08.check_singular_s(3 / 8 + 5e-4).correct
    wrong = nb08.check_singular_s(0.9)
    assert wrong.status == "incorrect" and "r = 0 or 2" in wrong.message
    assert "between 0" in nb08.check_singular_s(1.5).message


def test_exercise_3_damping():
    assert nb08.check_damping(0.1).correct
    fast = nb08.check_damping(0.02)
    assert fast.status == "incorrect" and "too fast" in fast.message
    off = nb08.check_damping(0.6)
    assert off.status == "incorrect" and "strays" in off.message
    assert "λ must be > 0" in nb08.check_damping(0.0).message


def test_self_check_verdict():
    assert nb08.check_undamped_verdict("inconclusive").correct
    assert nb08.check_undamped_verdict(" Inconclusive ").correct
    assert "real parts are 0" in nb08.check_undamped_verdict("stable").message
    assert "positive real part" in nb08.check_undamped_verdict("unstable").message
    assert "answer one of" in nb08.check_undamped_verdict("maybe").message


@pytest.mark.parametrize("check", [nb08.check_cubic, nb08.check_singular_s, nb08.check_damping,
                                   nb08.check_undamped_verdict])
def test_checks_survive_garbage_and_placeholder(check):
    assert check(...).status == "not attempted"
    for g in GARBAGE:
        r = check(g)
        assert isinstance(r, CheckResult) and r.status == "incorrect", (check.__name__, g)


def test_the_notebooks_stored_reference_solutions_pass():
    """Run every reference solution stored in notebook 08 after its setup cell: each check says correct."""
    from pathlib import Path

    import nbformat

    nb = nbformat.read(Path(__file__).resolve().parents[1] / "notebooks" / "08_trajectories.ipynb", as_version=4)
    setup = next(c.source for c in nb.cells if c.cell_type == "code")
    solutions = [c.metadata["ikcourse"]["solution"] for c in nb.cells
                 if "exercise" in c.metadata.get("tags", [])]
    assert len(solutions) == 4
    for src in solutions:
        ns: dict = {}
        exec(setup, ns)
        *body, last = src.strip().splitlines()
        exec("\n".join(body), ns)
        result = eval(last, ns)
        assert isinstance(result, CheckResult) and result.correct, (src, result)
