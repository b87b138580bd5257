"""nbgrader: the course's exercises as nbgrader source notebooks, graded by the real nbgrader.

The conversion is checked without nbgrader (every notebook: solution regions, test cells with
points, locked cells, points in the metadata, bad input). The ``once`` tests run nbgrader
0.9.6 from its own venv (``.venv-nbgrader/``, made on first use), in three course folders of
a third of the notebooks each (so the two test workers share them): ``generate_assignment`` on
every notebook, then ``autograde`` of two fake submissions of each: the source notebooks with
the reference solutions (full marks) and the untouched student copies from ``release/``
(zero, and no crash), and reads the scores from nbgrader's gradebook.
"""

from __future__ import annotations

import copy
import shutil

import nbformat
import pytest

import grading
import nbtools

NOTEBOOKS = nbtools.notebook_paths()


def _exercises(nb):
    return [c for c in nb.cells if c.cell_type == "code" and grading.EXERCISE_TAG in c.metadata.get("tags", [])]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_source_notebook_marks_solutions_tests_and_locked_cells(path):
    nb = nbformat.read(path, as_version=4)
    before = copy.deepcopy(nb)
    src = grading.source_notebook(nb, path.name)
    assert nb == before                                   # the course notebook is not changed
    exercises = _exercises(nb)
    meta = [c.metadata["nbgrader"] for c in src.cells]
    answers = [c for c, m in zip(src.cells, meta) if m["solution"]]
    tests = [c for c, m in zip(src.cells, meta) if m["grade"]]
    assert len(answers) == len(tests) == len(exercises) >= 1
    # every other cell is read-only; answers are editable; tests are locked and carry points
    assert all(m["locked"] for m in meta if not m["solution"])
    assert not any(m["locked"] for m in meta if m["solution"])
    assert all(m["points"] >= 1 and not m["solution"] for m in meta if m["grade"])
    assert len({m["grade_id"] for m in meta}) == len(meta)
    assert len(src.cells) == len(nb.cells) + len(exercises)
    for ex, answer, test in zip(exercises, answers, tests):
        lines = answer.source.splitlines()
        assert lines.count(grading.BEGIN) == 1 and lines.count(grading.END) == 1 and lines[-1] == grading.END
        begin = lines.index(grading.BEGIN)
        solution = ex.metadata["ikcourse"]["solution"].splitlines()
        # the region holds the solution's own lines; the exercise's `...` line stays above it
        assert lines[begin + 1:-1] == [s for s in solution[:-1] if s not in lines[:begin]]
        assert any("..." in line for line in lines[:begin])
        check = ex.source.splitlines()[-1]
        assert check in test.source and "assert verdict.correct" in test.source
        assert "solution" not in answer.metadata.get("ikcourse", {})   # no answer left in plain sight
    points = src.metadata["ikcourse"]["nbgrader"]
    assert points["total_points"] == sum(t.metadata["nbgrader"]["points"] for t in tests)
    assert [t["grade_id"] for t in points["tests"]] == [t.metadata["nbgrader"]["grade_id"] for t in tests]
    assert all(c.get("outputs", []) == [] for c in src.cells) and "widgets" not in src.metadata
    nbformat.validate(src)
    assert grading.source_notebook(nb, path.name) == src     # deterministic


def test_points_come_from_the_exercise_metadata_and_bad_input_is_named():
    nb = nbformat.read(NOTEBOOKS[0], as_version=4)
    ex = _exercises(nb)
    ex[0].metadata["ikcourse"]["points"] = 3
    meta = grading.source_notebook(nb, "x.ipynb").metadata["ikcourse"]["nbgrader"]
    assert meta["tests"][0]["points"] == 3 and meta["total_points"] == 3 + len(ex) - 1
    ex[0].metadata["ikcourse"]["points"] = 0
    with pytest.raises(ValueError, match="points"):
        grading.source_notebook(nb, "x.ipynb")
    ex[0].metadata["ikcourse"]["points"] = 1
    ex[1].metadata["ikcourse"]["solution"] = "count = 2"          # no check call at the end
    with pytest.raises(ValueError, match="exercise cell .* same check call"):
        grading.source_notebook(nb, "x.ipynb")
    del ex[1].metadata["ikcourse"]["solution"]
    with pytest.raises(ValueError, match="no metadata.ikcourse.solution"):
        grading.source_notebook(nb, "x.ipynb")
    with pytest.raises(ValueError, match="no exercise cells"):
        grading.source_notebook(nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# t")]), "y.ipynb")


#: three course folders (notebooks 1, 4, 7, 10 / 2, 5, 8 / 3, 6, 9), so that the two test workers
#: share nbgrader's work: halves took 3 and 6 minutes, and each nbgrader command costs ~3.5 s of
#: start-up, so one folder per notebook would add a minute and a half
THIRDS = {f"{i + 1}of3": NOTEBOOKS[i::3] for i in range(3)}


@pytest.mark.once
@pytest.mark.parametrize("third", sorted(THIRDS))
def test_nbgrader_generates_every_assignment_and_autogrades_both_submissions(third, tmp_path):
    notebooks = THIRDS[third]
    course = tmp_path / "course"
    sources = grading.write_course(notebooks, course)
    python = grading.nbgrader_python()
    grading.run_nbgrader(["generate_assignment", "*", "--force"], course, python)
    expected = {}
    for path, src in zip(notebooks, sources):
        name = src.parent.name
        release = course / "release" / name / src.name
        assert release.exists(), f"generate_assignment wrote no student copy of {name}"
        student = nbformat.read(release, as_version=4)
        text = "\n".join(c.source for c in student.cells)
        assert grading.BEGIN not in text and grading.CODE_STUB in text
        exercises = _exercises(nbformat.read(path, as_version=4))
        for c in exercises:
            _, _, answer, _ = grading.split_exercise(c.source, c.metadata["ikcourse"]["solution"])
            assert not any(line in text for line in answer if line.strip()), (name, answer)   # solutions gone
        for student_id, notebook in (("reference", src), ("blank", release)):
            folder = course / "submitted" / student_id / name
            folder.mkdir(parents=True)
            shutil.copyfile(notebook, folder / src.name)
        expected[name] = (nbformat.read(src, as_version=4).metadata["ikcourse"]["nbgrader"]["total_points"],
                          len(exercises))
    proc = grading.run_nbgrader(["autograde", "*"], course, python)
    assert "Traceback" not in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-3000:]
    rows = {(r["assignment"], r["student"]): r for r in grading.gradebook_scores(course, python)}
    assert sorted(rows) == sorted((name, who) for name in expected for who in ("blank", "reference"))
    for name, (total, n_exercises) in expected.items():
        ref, blank = rows[(name, "reference")], rows[(name, "blank")]
        assert ref["max_score"] == blank["max_score"] == total
        assert ref["score"] == total and ref["failed_tests"] == [], ref
        assert blank["score"] == 0 and len(blank["failed_tests"]) == n_exercises, blank
        assert (course / "autograded" / "blank" / name / f"{name}.ipynb").exists()


def test_the_thirds_grade_every_notebook_once():
    assert sorted(p for third in THIRDS.values() for p in third) == sorted(NOTEBOOKS)
