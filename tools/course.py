"""ikcourse's one entry point, for Windows, macOS and Linux (standard library only).

    python3 tools/course.py lab         open JupyterLab on notebook 01 (sets everything up first)
    python3 tools/course.py test        the whole test suite, as CI runs it (also under a second,
                                        newer Python when one is installed)
    python3 tools/course.py test ARGS   only the main pass, with pytest ARGS (e.g. -x tests/test_arm.py)
    python3 tools/course.py test --quick   the maintainer's loop (about 2 minutes): all but the tests
                                        that start servers or browsers or build venvs, solutions, PDFs
    python3 tools/course.py setup       only create / update the course's virtual environment
    python3 tools/course.py execute [NB ...]    re-execute notebooks in place (fresh kernel, outputs stored)
    python3 tools/course.py check [NB ...]      notebook hygiene report
    python3 tools/course.py bench       print the benchmark figures
    python3 tools/course.py slides      offline reveal.js decks of every notebook -> build/slides/
    python3 tools/course.py solutions   executed solutions copies of every notebook -> solutions/
    python3 tools/course.py pdf         PDF decks (+ speaker notes) and student handouts -> build/pdf/
    python3 tools/course.py grade       nbgrader source notebooks + generate_assignment -> build/nbgrader/
    python3 tools/course.py nav         regenerate the navigation (notebooks and README table)
    python3 tools/course.py present [NN_name.ipynb]   live slides: JupyterLab on presentation copies

On Windows use the launcher: ``py tools\\course.py lab``. Works from any directory.

This file only checks the Python version (3.11-3.14) (in syntax every Python can read, so an old one
gets a one-line message instead of a traceback) and hands over to ``tools/courselib.py``.
"""

import os
import sys

#: the Pythons the course runs on; 3.14 on the strength of tools/wheels.py (every pin has wheels)
SUPPORTED = ((3, 11), (3, 12), (3, 13), (3, 14))


def unsupported():
    """The one-line message for an interpreter outside SUPPORTED."""
    names = ", ".join("%d.%d" % v for v in SUPPORTED)
    return ("ikcourse needs Python %s (this is %d.%d at %s): install one from python.org "
            "(Windows, macOS), your package manager or pyenv, then run it, e.g. "
            "'python3.13 tools/course.py lab' or 'py -3.13 tools\\course.py lab'"
            % (names, sys.version_info[0], sys.version_info[1], sys.executable))


if __name__ == "__main__":
    if tuple(sys.version_info[:2]) not in SUPPORTED:
        sys.stderr.write(unsupported() + "\n")
        sys.exit(2)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import courselib  # noqa: E402  (only after the version check)

    sys.exit(courselib.main(sys.argv[1:]))
