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


#: test files that build or read the static decks in build/slides/: one xdist worker runs them
DECK_FILES = {"test_slides.py", "test_browser.py", "test_pdf.py"}


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n 2 --dist loadgroup`` (what tools/course.py test runs): every file's tests
    on one worker, in order (a notebook's cells share one kernel; module fixtures start servers
    once), and the files that share build/slides/ on the same worker."""
    if not hasattr(config, "workerinput") and config.getoption("dist", "no") == "no":
        return
    for item in items:
        name = item.path.name
        item.add_marker(pytest.mark.xdist_group("decks" if name in DECK_FILES else str(item.path)))
