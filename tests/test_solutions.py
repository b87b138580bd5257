"""Solutions and student copies from one source.

notebooks/ are the student copies (nbval runs them as part of the main suite). Here every
notebook's solutions copy is generated (tools/solutions.py, into a temporary folder), executed
in a fresh kernel, checked for hygiene, and run through nbval in strict mode; every check
must say "correct" on the solutions copy and "not attempted yet" on the student copy.
"""

import os
import re
import subprocess
import sys

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

import nbonce
import nbtools
import solutions

ROOT = nbtools.ROOT
NOTEBOOKS = nbtools.notebook_paths()
pytestmark = pytest.mark.once      # executes every solutions copy: main pass only


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_student_copy_says_not_attempted(path):
    results = solutions.exercise_verdicts(nbformat.read(path, as_version=4))
    assert results, f"{path.name} has no exercise"
    for cell, status, line in results:
        assert status == "not attempted", f"{path.name} cell {cell}: {line}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_solutions_copy_passes_every_check(path):
    """The solutions copy, executed once in this run (tools/nbonce.py), passes hygiene and every check."""
    student = nbformat.read(path, as_version=4)
    executed = nbonce.executed_solutions_path(path)
    sol = nbformat.read(executed, as_version=4)
    assert nbtools.hygiene_problems(executed) == []
    results = solutions.exercise_verdicts(sol)
    assert len(results) == sum(map(solutions.is_exercise, student.cells))
    for cell, status, line in results:
        assert status == "correct", f"solutions/{path.name} cell {cell}: {line}"
    # generated from the student copy: same cells, only the exercises differ, by their solution
    assert len(sol.cells) == len(student.cells)
    for i, (a, b) in enumerate(zip(student.cells, sol.cells)):
        if solutions.is_exercise(a):
            assert b.source == a.metadata["ikcourse"]["solution"] and "solution" in b.metadata["tags"]
        elif i == 0:
            assert b.source.startswith(a.source.split("\n")[0]) and "Solutions copy" in b.source
        else:
            assert b.source == a.source, f"cell {i} differs"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_solutions_copy_reproduces_the_student_copy_up_to_the_exercises(path):
    """Up to its first exercise a solutions copy runs the student copy's code, so its one execution
    must give the student copy's stored outputs exactly (byte for byte, images and widgets included):
    the strict comparison of the shared part. From the first exercise on, the verdicts differ
    (test_solutions_copy_passes_every_check)."""
    student = nbformat.read(path, as_version=4)
    sol = nbformat.read(nbonce.executed_solutions_path(path), as_version=4)
    first = next(i for i, c in enumerate(student.cells) if solutions.is_exercise(c))
    assert first > 0
    for i in range(first):
        a, b = student.cells[i], sol.cells[i]
        if a.cell_type == "code":
            assert (b.execution_count, b.outputs) == (a.execution_count, a.outputs), f"cell {i} differs"


def _nb(*cells):
    return new_notebook(cells=[new_markdown_cell("# 99 · Test"), *cells])


def test_a_wrong_or_missing_answer_is_reported():
    wrong = new_code_cell("x = 3\ncheck(x)", metadata={"tags": ["solution"]})
    wrong.outputs = [new_output("execute_result", {"text/plain": "❌ Not yet: 3 is off by 1."})]
    silent = new_code_cell("x = 2", metadata={"tags": ["exercise"], "ikcourse": {"solution": "x = 2"}})
    silent.outputs = [new_output("stream", name="stdout", text="hello\n")]
    later = new_code_cell("check(x)")
    later.outputs = [new_output("execute_result", {"text/plain": "✅ Correct."})]
    assert solutions.exercise_verdicts(_nb(wrong, silent, later)) == [
        (1, "incorrect", "❌ Not yet: 3 is off by 1."), (2, "correct", "✅ Correct.")]
    lonely = new_code_cell("x = ...", metadata={"tags": ["exercise"]})
    assert solutions.exercise_verdicts(_nb(lonely))[0][1] is None


def test_an_exercise_without_solution_is_an_error():
    cell = new_code_cell("x = ...", metadata={"tags": ["exercise"], "ikcourse": {"solution": " "}})
    with pytest.raises(ValueError, match="exercise cell 1 has no metadata.ikcourse.solution"):
        solutions.solution_copy(_nb(cell), "99_test.ipynb")


def test_execute_stores_a_cells_prints_as_one_stream():
    """A kernel may split one cell's prints into several stream messages depending on load."""
    cell = new_code_cell("for i in range(3): print(i)")
    cell.outputs = [new_output("stream", name="stdout", text="0\n"), new_output("stream", name="stdout", text="1\n"),
                    new_output("stream", name="stderr", text="w\n"), new_output("stream", name="stdout", text="2\n"),
                    new_output("stream", name="stdout", text="3\n")]
    nb = _nb(cell)
    nbtools.coalesce_streams(nb)
    assert [(o.name, o.text) for o in nb.cells[1].outputs] == [("stdout", "0\n1\n"), ("stderr", "w\n"),
                                                               ("stdout", "2\n3\n")]
