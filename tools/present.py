"""Presentation copies of the notebooks for the live slideshow (jupyterlab-slideshow).

Usage (from the repository root, inside the course's venv)::

    python tools/present.py [--out build/live] [NOTEBOOK ...]

Why a copy: the course's notebooks mark "continue the current slide" with
``slide_type: "-"``, as nbconvert and Jupyter's property inspector do, but
jupyterlab-slideshow 0.3.4 only treats a *missing* slide_type as "continue" and never shows
a "-" cell on any slide: the FK explorer, every figure and most code would vanish from the
live deck. The copy (git-ignored ``build/live/``) is the notebook with those ``"-"`` entries
removed and nothing else changed, so it is always generated, never edited.
``python3 tools/course.py present`` writes the copies and opens JupyterLab on them.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = ROOT / "build" / "live"


def live_copy(nb):
    """``nb`` with every ``slide_type: "-"`` removed (``nb`` itself is not changed)."""
    live = copy.deepcopy(nb)
    for cell in live.cells:
        show = cell.metadata.get("slideshow")
        if show is not None and show.get("slide_type") == "-":
            del show["slide_type"]
            if not show:
                del cell.metadata["slideshow"]
    return live


def build(notebooks: list[Path] | None = None, out: Path = DEFAULT_OUT) -> list[Path]:
    """Write the presentation copy of every notebook (default: all) into ``out``."""
    notebooks = notebooks or sorted(ROOT.glob("notebooks/*.ipynb"))
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks:
        target = out / path.name
        nbformat.write(live_copy(nbformat.read(path, as_version=4)), target)
        written.append(target)
    return written


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("notebooks", nargs="*", type=Path)
    args = parser.parse_args(argv)
    for target in build([p.resolve() for p in args.notebooks] or None, args.out.resolve()):
        print(f"wrote {target.relative_to(ROOT) if target.is_relative_to(ROOT) else target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
