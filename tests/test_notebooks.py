"""Notebook hygiene, and proof that the notebook checks can fail.

nbval (strict) re-runs every notebook and compares stored outputs; these tests make sure it
has something to compare (every code cell executed and stored, counts 1..n, no errors, no
machine paths, slideshow metadata everywhere), that a broken notebook is caught, and that
the stored outputs are exactly what a fresh execution produces.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

import nbonce
import nbtools

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = nbtools.notebook_paths()
FIRST = ROOT / "notebooks" / "01_two_worlds.ipynb"


def test_notebooks_exist():
    assert FIRST in NOTEBOOKS
    assert all(re.fullmatch(r"\d\d_[a-z0-9_]+\.ipynb", p.name) for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_hygiene(path):
    assert nbtools.hygiene_problems(path) == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_skeleton(path):
    """Title, learning objectives, summary, exercises and a Next link, in that order."""
    nb = nbformat.read(path, as_version=4)
    text = [c.source for c in nb.cells if c.cell_type == "markdown"]
    assert text[0].startswith(f"# {path.name[:2]} · ")
    marks = ["Learning objectives", "## Self-check", "## Summary", "## Exercises", "## Next"]
    positions = [next((i for i, t in enumerate(text) if m in t), None) for m in marks]
    assert None not in positions, dict(zip(marks, positions))
    assert positions == sorted(positions)
    assert any(c.cell_type == "code" and "exercise" in c.metadata.get("tags", []) for c in nb.cells)
    for cell in nb.cells:
        if "exercise" in cell.metadata.get("tags", []):
            assert "..." in cell.source and cell.metadata["ikcourse"]["solution"].strip()


def _copy(tmp_path, nb, name="broken.ipynb"):
    out = tmp_path / name
    nbformat.write(nb, out)
    return out


def test_hygiene_catches_cleared_outputs_and_bad_order(tmp_path):
    nb = nbformat.read(FIRST, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    problems = nbtools.hygiene_problems(_copy(tmp_path, nb))
    assert any("not executed" in p for p in problems) and any("no stored output" in p for p in problems)

    nb = nbformat.read(FIRST, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    code[0].execution_count, code[1].execution_count = 2, 1
    del nb.cells[0].metadata["slideshow"]
    code[2].outputs.append(nbformat.v4.new_output("error", ename="NameError", evalue="x", traceback=[]))
    code[3].outputs.append(nbformat.v4.new_output("stream", name="stdout", text="/root/secret/file.py\n"))
    code[4].metadata["tags"] = ["nbval-ignore-output"]
    problems = "\n".join(nbtools.hygiene_problems(_copy(tmp_path, nb)))
    for expected in ("not 1..", "slideshow", "stored error", "machine path", "displays no widget"):
        assert expected in problems


def test_hygiene_catches_unlabelled_axes_and_low_resolution_figures(tmp_path):
    nb = nbformat.read(FIRST, as_version=4)
    figures = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
               if str(o.get("data", {}).get("text/plain", "")).startswith("<Figure size")]
    assert len(figures) >= 2
    figures[0].metadata["image/png"][nbtools.UNLABELLED_KEY] = ["axes 1: y"]
    del figures[1].metadata["image/png"]["width"]
    problems = "\n".join(nbtools.hygiene_problems(_copy(tmp_path, nb)))
    assert "unlabelled axes (axes 1: y)" in problems and "default resolution" in problems


def test_sharp_figures_records_unlabelled_axes():
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from ikcourse import plotting
    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("t (s)")
    data, meta = plotting._png_at_dpi(fig, 150)
    assert meta["width"] < 400 < 150 * 4 and meta[plotting.UNLABELLED_KEY] == ["axes 1: y"]
    ax.set_ylabel("x (m)")
    assert plotting.UNLABELLED_KEY not in plotting._png_at_dpi(fig, 150)[1]
    assert plotting.UNLABELLED_KEY == nbtools.UNLABELLED_KEY


def _nbval_once(tmp_path, *notebooks):
    """pytest --nbval (strict) over ``notebooks`` in a child process, with the executions of this run."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tools")])}
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=", "-p", "nbonce",
         "--nbval", *map(str, notebooks)],
        cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600)


def test_nbval_catches_an_edited_stored_number(tmp_path):
    """The check this suite runs (nbval's comparison over the run's one execution) fails on an edit.

    The copies have notebook 01's code, so they read notebook 01's execution in this run.
    """
    nb = nbformat.read(FIRST, as_version=4)
    (tmp_path / "good").mkdir(), (tmp_path / "edited").mkdir()
    good = _copy(tmp_path, nb, f"good/{FIRST.name}")
    for cell in nb.cells:
        outs = [o for o in cell.get("outputs", []) if o.output_type == "stream" and "3.5981" in o.text]
        if outs:
            outs[0].text = outs[0].text.replace("y = 3.5981", "y = 3.5982", 1)
            break
    else:
        pytest.fail("notebook 01 no longer prints the lecture's y = 3.5981")
    bad = _copy(tmp_path, nb, f"edited/{FIRST.name}")
    proc = _nbval_once(tmp_path, good, bad)
    summary = proc.stdout.strip().splitlines()[-1]
    assert proc.returncode == 1, proc.stdout[-3000:]
    assert re.search(r"\b1 failed\b", summary), summary        # only the edited copy fails
    assert f"FAILED edited/{FIRST.name}" in proc.stdout and "3.5982" in proc.stdout
    n_code = sum(c.cell_type == "code" for c in nb.cells)
    assert re.search(rf"\b{2 * n_code - 1} passed\b", summary), summary


def test_nbval_once_fails_a_cell_that_raises_and_executes_once(tmp_path):
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("import os\nprint(os.getpid())"), nbformat.v4.new_code_cell("1 / 0"),
        nbformat.v4.new_code_cell("1 / 0", metadata={"tags": ["raises-exception"]})])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    path = _copy(tmp_path, nb, "raises.ipynb")
    first = nbonce.executed_path(path)
    nb = nbformat.read(first, as_version=4)           # stored = executed (the kernel's pid included)
    nbformat.write(nb, path)
    assert nbonce.executed_path(path) == first                  # same code: not executed again
    proc = _nbval_once(tmp_path, path)
    summary = proc.stdout.strip().splitlines()[-1]
    assert re.search(r"\b1 failed\b", summary) and re.search(r"\b2 passed\b", summary), proc.stdout[-3000:]
    assert "ZeroDivisionError" in proc.stdout and "Cell 1" in proc.stdout


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_stored_outputs_are_a_fresh_execution(path):
    """Byte-identical after re-execution: outputs (images included) come from running, not editing.

    The execution is this run's one execution of the notebook (tools/nbonce.py), which nbval's
    strict comparison of the same run also reads.
    """
    out = nbonce.executed_path(path)
    stored, fresh = json.loads(path.read_text()), json.loads(out.read_text())
    for i, (a, b) in enumerate(zip(stored["cells"], fresh["cells"])):
        assert a == b, f"cell {i} differs from a fresh execution: run python tools/nbtools.py execute {path.name}"
    assert stored == fresh
