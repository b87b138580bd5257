"""Shared test settings: tools/ importable, deterministic hypothesis, Agg in this process.

MPLBACKEND is deliberately not set: kernels started by nbval and nbclient inherit the
environment, and the notebooks must run with Jupyter's inline backend.
"""

import sys
from pathlib import Path

import matplotlib
from hypothesis import HealthCheck, settings

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
matplotlib.use("Agg")

# Derandomized: every run draws the same examples, so CI is reproducible.
settings.register_profile("ikcourse", derandomize=True, max_examples=100, deadline=None,
                          database=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ikcourse")
