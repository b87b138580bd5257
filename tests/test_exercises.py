"""Every exercise check: 'not attempted' for the placeholder, correct for a reference answer,
a hint for a wrong one, and never an exception."""

import numpy as np
import pytest
import sympy as sp

from ikcourse import PlanarArm
from ikcourse.exercises import (CheckResult, check_expression, check_number, check_point, check_reaches,
                                is_placeholder, nb01, run_check)

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object()]


def test_generic_checks_three_verdicts():
    assert check_number(..., 1.0).status == "not attempted"
    assert check_number(1.0, 1.0).correct
    assert check_number(1.1, 1.0).status == "incorrect"
    assert check_point([1.0, ...], [1.0, 2.0]).status == "not attempted"
    assert check_point([1.0, 2.0], [1.0, 2.0]).correct
    assert not check_point([1.0, 2.5], [1.0, 2.0])
    t, L = sp.symbols("t L")
    assert check_expression(L * sp.cos(t) ** 2 + L * sp.sin(t) ** 2, L).correct
    assert check_expression(L * sp.cos(t), L).status == "incorrect"


def test_reaches_accepts_every_branch_and_any_turn():
    arm = PlanarArm([1.0, 1.0])
    for q in ([0.0, np.pi / 2], [np.pi / 2, -np.pi / 2], [2 * np.pi, np.pi / 2 + 4 * np.pi]):
        assert check_reaches(arm, q, [1.0, 1.0]).correct
    wrong = check_reaches(arm, [90, 0], [1.0, 1.0])
    assert wrong.status == "incorrect" and "radians" in wrong.message


@pytest.mark.parametrize("answer", GARBAGE)
def test_checks_never_raise(answer):
    for result in (check_number(answer, 1.0), check_point(answer, [1.0, 2.0]),
                   check_reaches(PlanarArm([1.0, 1.0]), answer, [1.0, 1.0]),
                   check_expression(answer, sp.Symbol("x")),
                   nb01.check_tip_by_hand(answer), nb01.check_reaching_angles(answer),
                   nb01.check_reach_radii(answer), nb01.check_solution_count(answer)):
        assert isinstance(result, CheckResult)
        assert result.status in ("incorrect", "not attempted")


def test_placeholder_detection():
    assert is_placeholder(...) and is_placeholder((1, ...)) and is_placeholder({"a": ...})
    assert not is_placeholder(0) and not is_placeholder(np.zeros(2))
    assert run_check(..., lambda a: (True, "")).status == "not attempted"


def test_nb01_reference_solutions_pass_and_wrong_answers_get_hints():
    t1, t12 = np.radians(30.0), np.radians(75.0)
    assert nb01.check_tip_by_hand((2 * np.cos(t1) + np.cos(t12), 2 * np.sin(t1) + np.sin(t12))).correct
    wrong = nb01.check_tip_by_hand((2 * np.cos(t1) + np.cos(np.radians(45)), 2 * np.sin(t1) + np.sin(np.radians(45))))
    assert wrong.status == "incorrect" and "θ1 + θ2" in wrong.message

    assert nb01.check_reaching_angles((0.0, np.pi / 2)).correct
    assert nb01.check_reaching_angles((np.pi / 2, -np.pi / 2)).correct
    assert not nb01.check_reaching_angles((0.0, 90.0))

    assert nb01.check_reach_radii((0.5, 5.5)).correct
    assert "fold" in nb01.check_reach_radii((0.0, 5.5)).message

    assert nb01.check_solution_count(2).correct
    for k in (0, 1, 3, 2.5):
        assert nb01.check_solution_count(k).status == "incorrect"


def test_results_show_as_one_line():
    assert repr(check_number(..., 1.0)).startswith("⏳ Not attempted yet")
    assert repr(check_number(1.0, 1.0)) == "✅ Correct."
    assert repr(check_number(3.0, 1.0)).startswith("❌ Not yet: 3 is off by 2")
