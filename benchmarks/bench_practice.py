"""The shoot-out of notebook 10: CCD, FABRIK, the course's pinv / DLS / LM and scipy's least squares.

Run: ``.venv/bin/python benchmarks/bench_practice.py`` (a few minutes on 2 cores; ``--quick``
uses 500 targets instead of 10⁴).

* Arms: the lecture's 3-link arm (2, 1, 1), position task, and seven unit links.
* Targets: 10⁴ tip positions FK(θ), θ uniform in the joint limits ±2 rad (seeded), so every
  target is reachable, within the limits too; every solver starts at θ = 0.3 on every joint,
  tol 1e-9, at most 500 iterations (CCD sweeps, FABRIK passes, trf iterations, steps).
  "pinv" is Newton's step for a redundant arm (the minimum-norm solution of J h = F).
* Columns: success rate; median iterations over all targets; µs per target (the whole
  batch's wall time / N — least squares is a Python loop, scipy is not batched); joint-path
  smoothness along a circle of 100 waypoints solved one after another, each from the
  previous answer (Σ‖Δθ‖ and the largest single-joint jump max|Δθ_i|, radians); with the
  limits given: success rate and answers outside them; without: the fraction outside them.
* The QP step of :mod:`ikcourse.diffik` (DAQP) against the DLS law: µs per step.

All the logic is :func:`ikcourse.practice.shootout` (notebook 10 runs it on a smaller
sample); this script only prints. Figures are from one run (medians of repeats for the QP
step); absolute times vary between machines and runs (these machines are shared), ratios less.
"""

from __future__ import annotations

import sys

import numpy as np

from ikcourse import PlanarArm
from ikcourse.practice import (SHOOTOUT_METHODS, circle_waypoints, qp_step_timing,
                               reachable_targets, shootout)

QUICK = "--quick" in sys.argv
N_TARGETS = 500 if QUICK else 10_000
TOL = 1e-9
MAX_ITER = 500
LIMIT = 2.0
ARMS = {"3-link (2, 1, 1)": PlanarArm([2.0, 1.0, 1.0]), "7-link (unit)": PlanarArm([1.0] * 7)}


def fmt(value, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def shootout_table() -> None:
    print(f"Shoot-out: {N_TARGETS} reachable targets per arm (θ uniform in ±{LIMIT:g} rad), start "
          f"θ = 0.3, tol {TOL:g}, max_iter {MAX_ITER}")
    head = (f"{'arm':18s} {'method':14s} {'success':>8s} {'med it':>7s} {'µs/target':>10s} "
            f"{'path Σ|Δθ|':>11s} {'max|Δθ_i|':>10s} {'limited':>8s} {'violations':>10s} "
            f"{'outside':>8s}")
    print(head)
    for label, arm in ARMS.items():
        bounds = [[-LIMIT, LIMIT]] * arm.n
        T = reachable_targets(arm, N_TARGETS, seed=1, bounds=bounds)
        rows = shootout(arm, T, np.full(arm.n, 0.3), SHOOTOUT_METHODS, tol=TOL, max_iter=MAX_ITER,
                        bounds=bounds, path=circle_waypoints(arm, 100))
        for r in rows:
            print(f"{label:18s} {r.method:14s} {100 * r.success:7.2f}% {r.median_iterations:7.0f} "
                  f"{fmt(r.us_per_target, '10.1f')} {fmt(r.path_length, '11.2f')} "
                  f"{fmt(r.path_max_step, '10.3f')} {100 * r.limited_success:7.2f}% "
                  f"{r.limit_violations:10d} {100 * r.outside_unlimited:7.2f}%")


def qp_table() -> None:
    steps = 300 if QUICK else 2000
    print(f"\nDifferential IK step ({steps} random steps, limits ±1.2 rad and 2 rad/s, Δt 0.01 s; "
          "median of 3 runs)")
    print(f"{'arm':18s} {'QP (qp_rates)':>14s} {'QP core':>9s} {'DLS law':>9s}   µs per step")
    for label, arm in ARMS.items():
        t = qp_step_timing(arm, steps=steps, seed=0)
        print(f"{label:18s} {t['qp']:14.1f} {t['qp_core']:9.1f} {t['dls']:9.1f}")


if __name__ == "__main__":
    shootout_table()
    qp_table()
