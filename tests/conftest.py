"""Shared test settings: tools/ importable, deterministic hypothesis, Agg in this process.

MPLBACKEND is deliberately not set: kernels started by nbval and nbclient inherit the
environment, and the notebooks must run with Jupyter's inline backend.
"""

import sys
from pathlib import Path

import matplotlib
import pytest
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
matplotlib.use("Agg")

# Derandomized: every run draws the same examples, so CI is reproducible.
settings.register_profile("ikcourse", derandomize=True, max_examples=100, deadline=None,
                          database=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ikcourse")


def pytest_configure(config):
    """With ``--nbval`` (pyproject's addopts), each notebook is executed once per run and nbval's
    strict comparison reads that execution (tools/nbonce.py), as do the freshness check and the
    solutions tests."""
    if config.getoption("nbval", False) and not config.getoption("nbval_lax", False):
        import nbonce
        nbonce.install(config)


#: test files whose tests of one notebook need nothing from the tests of another (no module
#: fixture, a notebook's execution comes from tools/nbonce.py's shared store, decks and PDFs are
#: built under tools/buildlock.py's locks): one xdist group per parameter (a notebook; nbgrader's
#: third of the course), so both workers share them
SPREAD_FILES = {"test_notebooks.py", "test_solutions.py", "test_pdf.py", "test_grading.py"}
#: the longest groups start first, so that neither worker is left with one of them at the end
#: (measured: nbgrader 2-4 min per third of the course, a notebook's PDFs 10-35 s, the browser file ~3 min)
LONG_FIRST = ("test_browser.py", "test_hub.py", "test_grading.py", "test_pdf.py", "test_repo2docker.py",
              "test_solutions.py")


def xdist_group(item) -> str:
    """The group of ``item``: its file, or, for a parametrized test in a SPREAD_FILES file, its file
    and its parameters (a notebook: that notebook's tests in the file stay together)."""
    callspec = getattr(item, "callspec", None)
    if item.path.name in SPREAD_FILES and callspec is not None:
        return f"{item.path}::{callspec.id}"
    return str(item.path)


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n 2 --dist loadgroup`` (what tools/course.py test runs): every file's tests
    on one worker, in order (a notebook's cells share one kernel; module fixtures start servers
    once), except SPREAD_FILES, whose notebooks are spread over both workers; the long groups
    are queued first."""
    if not hasattr(config, "workerinput") and config.getoption("dist", "no") == "no":
        return
    for item in items:
        item.add_marker(pytest.mark.xdist_group(xdist_group(item)))
    rank = {name: i for i, name in enumerate(LONG_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))     # stable: order within a file kept
