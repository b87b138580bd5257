"""Benchmarks of notebook 06: batched Newton-Raphson, the ‖F‖ heatmap, the basins map.

Run: ``.venv/bin/python benchmarks/bench_newton.py`` (or ``python3 tools/course.py bench``).

Figures are medians over repeats measured in this one run, and ratios between them, because
these machines are noisy (2 shared cores); absolute numbers vary from run to run, ratios less.
Each figure is printed as wall-clock time and, in brackets, the process's CPU time: when other
jobs share the cores, the wall clock includes waiting for a core and the CPU time does not.

* Batched Newton, 3-link pose task (L = 2, 1, 1), 10⁵ random reachable targets, one
  :func:`ikcourse.solve` call; starts within ±0.3 rad of a solution (a robot tracking a path)
  and, harder, from the lecture's fixed start (π/3, π/6, π/6). µs per target; goal ≤ 8 µs.
  Against it, in the same run, a Python loop calling ``solve`` once per target (on a 2 000-target
  subset, per target).
* Gauss elimination against the explicit inverse: 10⁵ stacked 3×3 systems.
* ‖F‖ heatmap: :func:`ikcourse.landscape.residual_landscape`, 500 x 500 grid. Goal ≤ 30 ms.
* Basins of attraction: ``solve`` from every start of a 400 x 400 grid, ``max_iter=30``, 2-link
  arm. Goal ≤ 1 s.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from ikcourse import PlanarArm, solve
from ikcourse.landscape import residual_landscape


class Timing(float):
    """A median wall-clock time in seconds that also carries the median CPU time (``.cpu``)."""

    cpu: float

    def __new__(cls, wall: float, cpu: float) -> "Timing":
        obj = super().__new__(cls, wall)
        obj.cpu = cpu
        return obj

    def scaled(self, factor: float) -> str:
        return f"{self * factor:8.2f} [cpu {self.cpu * factor:8.2f}]"


def median_s(fn, repeats: int) -> Timing:
    fn()  # warm up
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return Timing(statistics.median(wall), statistics.median(cpu))


def bench_batched(n_targets: int = 100_000, n_loop: int = 2_000, repeats: int = 5) -> dict:
    arm = PlanarArm([2.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    q_true = rng.uniform(-np.pi, np.pi, (n_targets, 3))
    targets = arm.pose(q_true)
    near = q_true + rng.uniform(-0.3, 0.3, q_true.shape)
    lecture = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
    out = {}
    for name, starts in (("near", near), ("lecture start", lecture)):
        res = solve(arm, targets, starts)
        t = median_s(lambda: solve(arm, targets, starts), repeats)
        out[name] = dict(t=t, us=1e6 * t / n_targets, success=float(res.success.mean()),
                         median_iter=float(np.median(res.iterations[res.success])))

    def loop():
        for i in range(n_loop):
            solve(arm, targets[i], near[i])

    out["loop"] = median_s(loop, max(1, repeats // 2))
    out["n"], out["n_loop"] = n_targets, n_loop
    return out


def bench_gauss_vs_inverse(n: int = 100_000, repeats: int = 7) -> tuple[Timing, Timing]:
    arm = PlanarArm([2.0, 1.0, 1.0])
    J = arm.jacobian(np.random.default_rng(0).uniform(-np.pi, np.pi, (n, 3)), "pose")
    F = np.random.default_rng(1).normal(size=(n, 3, 1))
    return (median_s(lambda: np.linalg.solve(J, F), repeats),
            median_s(lambda: np.linalg.inv(J) @ F, repeats))


def bench_heatmap(repeats: int = 15) -> Timing:
    arm = PlanarArm([2.0, 1.0])
    return median_s(lambda: residual_landscape(arm, [1.0, 2.0], resolution=500), repeats)


def bench_basins(size: int = 400, max_iter: int = 30, repeats: int = 3) -> tuple[Timing, float]:
    arm = PlanarArm([2.0, 1.0])
    grid = np.linspace(-np.pi, np.pi, size)
    starts = np.stack(np.meshgrid(grid, grid), axis=-1)
    res = solve(arm, [1.0, 2.0], starts, max_iter=max_iter)
    return median_s(lambda: solve(arm, [1.0, 2.0], starts, max_iter=max_iter), repeats), \
        float(res.success.mean())


def main(argv: list[str]) -> None:
    import os
    print(f"load average when starting: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    b = bench_batched()
    print("Batched Newton, 3-link pose task, 10^5 random reachable targets (median, µs per target):")
    for name in ("near", "lecture start"):
        r = b[name]
        print(f"  starts {name:>13}: {r['t'].scaled(1e6 / b['n'])}   (goal <= 8 µs; converged "
              f"{r['success']:.2%}, median {r['median_iter']:.0f} iterations)")
    loop = b["loop"]
    print(f"  loop over targets  : {loop.scaled(1e6 / b['n_loop'])}   (one solve() per target, "
          f"{b['n_loop']} targets, starts near)")
    near = b["near"]["t"]
    print(f"  batched speed-up   : {(loop / b['n_loop']) / (near / b['n']):8.1f} x "
          f"[cpu {(loop.cpu / b['n_loop']) / (near.cpu / b['n']):.1f} x]")
    g, inv = bench_gauss_vs_inverse()
    print(f"10^5 stacked 3x3 systems (ms): np.linalg.solve {g.scaled(1e3)}, inv(J) @ F {inv.scaled(1e3)}"
          f"  -> inverse / solve = {inv / g:.2f} [cpu {inv.cpu / g.cpu:.2f}]")
    print(f"‖F‖ heatmap 500 x 500 (median, ms): {bench_heatmap().scaled(1e3)}   (goal <= 30 ms)")
    t, ok = bench_basins()
    print(f"basins 400 x 400 starts x 30 iterations (median, ms): {t.scaled(1e3)}   (goal <= 1000 ms; "
          f"{ok:.1%} converged)")


if __name__ == "__main__":
    main(sys.argv[1:])
