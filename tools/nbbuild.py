"""A tiny authoring helper: write a course notebook from a list of cells.

Notebooks are the source of truth; this only saves typing slideshow metadata when a
notebook is first written from a script::

    from nbbuild import md, code, notes, write
    write("notebooks/01_two_worlds.ipynb", [
        md("# Title", slide="slide"),
        notes("Say this to the room."),
        code("x = 1\\nx"),
    ])

then ``python tools/nbtools.py execute notebooks/01_two_worlds.ipynb``.

Conventions: ``slide`` is one of slide, subslide, fragment, skip, notes or "-"
(continue the current slide). Widget cells get ``widget=True`` (tag
``nbval-ignore-output``). An exercise cell (``exercise(...)``) holds the student's
placeholder and carries the reference solution in ``metadata.ikcourse.solution``.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook


def _meta(slide: str, tags=(), **extra) -> dict:
    meta = {"slideshow": {"slide_type": slide}}
    if tags:
        meta["tags"] = list(tags)
    meta.update(extra)
    return meta


def md(text: str, slide: str = "-") -> nbformat.NotebookNode:
    """A markdown cell."""
    return new_markdown_cell(text.strip("\n"), metadata=_meta(slide))


def notes(text: str) -> nbformat.NotebookNode:
    """Speaker notes: a markdown cell with slide_type ``notes``."""
    return new_markdown_cell(text.strip("\n"), metadata=_meta("notes"))


def code(src: str, slide: str = "-", *, widget: bool = False, tags=()) -> nbformat.NotebookNode:
    """A code cell; ``widget=True`` tags it ``nbval-ignore-output``."""
    tags = list(tags) + (["nbval-ignore-output"] if widget else [])
    return new_code_cell(src.strip("\n"), metadata=_meta(slide, tags))


def exercise(src: str, solution: str, slide: str = "-") -> nbformat.NotebookNode:
    """A student's exercise cell (with the ``...`` placeholder) and its reference solution."""
    return new_code_cell(src.strip("\n"), metadata=_meta(
        slide, ["exercise"], ikcourse={"solution": solution.strip("\n")}))


def write(path: str | Path, cells: list, title: str | None = None) -> Path:
    """Write the notebook with the course's kernelspec and language metadata."""
    nb = new_notebook(cells=cells, metadata={
        "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
        "language_info": {"name": "python", "pygments_lexer": "ipython3"},
    })
    if title:
        nb.metadata["title"] = title
    path = Path(path)
    nbformat.write(nb, path)
    return path
