"""Three costs issue 17 cut, each measured against what it replaced in this one run.

Run: ``.venv/bin/python benchmarks/bench_numerics.py`` (about 30 s; or ``tools/course.py bench``).

* **Inline figure**: ``ikcourse.plotting._png_at_dpi`` (the PNG a notebook stores, 150 dpi) of a
  three-panel constrained-layout figure with log axes, like notebook 08's. It reads the
  unlabelled-axes metadata from the draw ``print_figure`` has just made; before, it called
  ``unlabelled_axes``, which draws the figure once more (``draw_without_rendering``). "before" is
  therefore timed as ``_png_at_dpi`` plus that draw. Medians of interleaved rounds.
* **J Jᵀ of the damped solve** for 2000 Jacobians of 3 × 3 (the 3-link pose task):
  ``ikcourse.methods._gram`` (sums of products in index order, vectors over the batch) against
  ``J @ Jᵀ`` (numpy's matmul: one BLAS call per matrix), and the whole LM solve of 2000 targets
  for scale. Medians of interleaved rounds.
* **The damped 3 x 3 solve** of the same 2000 problems, (J Jᵀ + λ² I) y = F with λ = 0.1:
  ``ikcourse.methods._ldl_solve`` (symmetric elimination without pivoting, vectors over the batch)
  against what it replaced, LAPACK's partial pivoting written out element by element
  (``methods._lu_solve3``, used from 320 problems) and ``np.linalg.solve`` (LAPACK, used below);
  all three solve the same systems. Medians of interleaved rounds.

Figures are medians of this one run on a shared machine; the ratios are the figures to quote.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import median_ms  # noqa: E402

ROUNDS = 9


def interleaved(fns: dict, rounds: int, repeats: int) -> dict:
    """Median ms of each function, the functions timed in turn in every round."""
    samples = {key: [] for key in fns}
    for _ in range(rounds):
        for key, fn in fns.items():
            samples[key].append(median_ms(fn, repeats))
    return {key: float(np.median(v)) for key, v in samples.items()}


def figure():
    """A figure like notebook 08's joint-speed / error / tip panels."""
    from matplotlib.figure import Figure
    t = np.linspace(0.0, 2.0, 1001)
    fig = Figure(figsize=(10, 3.9), layout="constrained")
    axes = fig.subplots(1, 3)
    for k in (1.0, 3.0):
        axes[0].semilogy(t[1:], np.exp(-k * t[1:]) + 1e-3, lw=2, label=f"k = {k:g}")
        axes[1].semilogy(t, np.exp(-3 * k * t) + 1e-6, lw=2)
        axes[2].plot(np.cos(k * t), 0.02 * np.sin(t), lw=2)
    for ax, (x, y) in zip(axes, [("t (s)", "speed"), ("t (s)", "error (m)"), ("x (m)", "y (m)")]):
        ax.set(xlabel=x, ylabel=y, title=y)
        ax.grid(True, alpha=0.4)
    axes[0].legend(fontsize=8)
    return fig


def main() -> int:
    from ikcourse import PlanarArm, solve
    from ikcourse.methods import _gram, _ldl_solve, _lu_solve3
    from ikcourse.plotting import FIGURE_DPI, _png_at_dpi, unlabelled_axes

    fig = figure()
    _png_at_dpi(fig, FIGURE_DPI)
    fig_ms = interleaved({"before": lambda: (_png_at_dpi(fig, FIGURE_DPI), unlabelled_axes(fig)),
                          "now": lambda: _png_at_dpi(fig, FIGURE_DPI)}, ROUNDS, 1)
    print("inline PNG of a 3-panel figure at 150 dpi (ms, median of "
          f"{ROUNDS} interleaved rounds)")
    print(f"  three draws (before): {fig_ms['before']:8.1f}")
    print(f"  two draws (now):      {fig_ms['now']:8.1f}   now / before {fig_ms['now'] / fig_ms['before']:.2f}")

    arm = PlanarArm([2.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (2000, 3))
    _, J = arm._fused(q, arm.pose(rng.uniform(-np.pi, np.pi, (2000, 3))), "pose")
    Jt = np.swapaxes(J, -1, -2)
    targets, q0 = arm.pose(q), np.full(3, 0.3)
    gram_ms = interleaved({"blas": lambda: J @ Jt, "gram": lambda: _gram(J, True)}, ROUNDS, 50)
    lm_ms = interleaved({"lm": lambda: solve(arm, targets, q0, method="lm", tol=1e-10)}, ROUNDS, 3)["lm"]
    print(f"\nJ Jᵀ of 2000 Jacobians 3 x 3 (µs, median of {ROUNDS} interleaved rounds)")
    print(f"  J @ Jᵀ (BLAS per matrix): {1e3 * gram_ms['blas']:8.1f}")
    print(f"  methods._gram:            {1e3 * gram_ms['gram']:8.1f}   gram / BLAS {gram_ms['gram'] / gram_ms['blas']:.2f}")
    print(f"  (one LM solve of 2000 targets, for scale: {lm_ms:.1f} ms)")

    G, F = _gram(J, True), rng.normal(size=(2000, 3))
    A = G.transpose(2, 0, 1) + 0.01 * np.eye(3)                     # (K, 3, 3)
    M = np.empty((3, 4, 2000))
    M[:, :3], M[:, 3] = A.transpose(1, 2, 0), F.T
    with np.errstate(all="ignore"):
        solve_ms = interleaved({"lapack": lambda: np.linalg.solve(A, F[..., None]),
                                "pivoting": lambda: _lu_solve3(M),
                                "ldl": lambda: _ldl_solve(G, 0.01, F.T)}, ROUNDS, 50)
        agree = float(np.abs(_ldl_solve(G, 0.01, F.T) - _lu_solve3(M)).max())
    print(f"\n(J Jᵀ + λ² I) y = F for the same 2000 Jacobians, λ = 0.1 (µs, median of {ROUNDS} interleaved rounds)")
    print(f"  np.linalg.solve (LAPACK):           {1e3 * solve_ms['lapack']:8.1f}")
    print(f"  partial pivoting, elementwise:      {1e3 * solve_ms['pivoting']:8.1f}")
    print(f"  methods._ldl_solve:                 {1e3 * solve_ms['ldl']:8.1f}   "
          f"ldl / pivoting {solve_ms['ldl'] / solve_ms['pivoting']:.2f}, ldl / LAPACK {solve_ms['ldl'] / solve_ms['lapack']:.2f}")
    print(f"  (largest difference between the two elementwise solutions: {agree:.1e})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
