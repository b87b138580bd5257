"""Benchmark of the IK methods: µs per target, batched and looped, success rates, and the robust mode.

Run: ``.venv/bin/python benchmarks/bench_methods.py`` (about a minute on 2 cores; ``--quick``
uses 10x smaller samples and does not check the 100 % claim).

* Methods (newton, transpose, pinv, dls, lm) on the 2-link position task and the lecture's
  3-link arm (pose and position tasks): ``N_BATCH`` targets FK(θ), θ uniform in [−π, π)ⁿ
  (seeded), all from the start θ = 0.3 on every joint, tol 1e-10, max_iter 50 (transpose:
  500). "batched" is one ``solve`` call for all targets (median of 3 runs), "looped" one call
  per target in a Python loop (``N_LOOP`` targets) — the cost of the Python-level loop.
* Robust mode: ``solve(..., method="lm", restarts=8, seed=0)`` on 10⁵ targets for each of
  the four tasks of the course's claim (2-link position, 3-link pose, 3-link position,
  7-link position), with and without closed-form seeds: success rate, attempts needed,
  µs per target. The script exits with status 1 if any is below 100.000 %.
* roboticstoolbox-python (``ik_LM``, C++): not a course dependency; the comparison is
  ``benchmarks/bench_rtb.py``, run in its own venv (``python3 benchmarks/bench_rtb.py --setup``
  once, then ``python3 benchmarks/bench_rtb.py``). This script only says so.

Figures are medians measured in this one run; absolute times vary between machines and runs
(these machines are shared), ratios much less.
"""

from __future__ import annotations

import importlib.util
import statistics
import sys
import time

import numpy as np

from ikcourse import PlanarArm, solve

QUICK = "--quick" in sys.argv
N_BATCH = 1_000 if QUICK else 10_000
N_LOOP = 100 if QUICK else 300
N_ROBUST = 10_000 if QUICK else 100_000
TOL = 1e-10
METHOD_NAMES = ("newton", "transpose", "pinv", "dls", "lm")

ARM2 = PlanarArm([2.0, 1.0])
ARM3 = PlanarArm([2.0, 1.0, 1.0])
ARM7 = PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])


def targets(arm: PlanarArm, task: str, count: int, seed: int) -> np.ndarray:
    q = np.random.default_rng(seed).uniform(-np.pi, np.pi, (count, arm.n))
    return arm.fk(q) if task == "position" else arm.pose(q)


def timed(fn, repeats: int = 3):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def methods_table() -> None:
    print(f"Methods: {N_BATCH} targets FK(uniform θ), start θ = 0.3 each joint, tol {TOL:g}")
    print(f"{'task':18s} {'method':10s} {'success':>9s} {'med it':>7s} {'p95 it':>7s} "
          f"{'batched µs':>11s} {'looped µs':>10s} {'ratio':>6s}")
    for arm, task, label in [(ARM2, "position", "2-link position"), (ARM3, "pose", "3-link pose"),
                             (ARM3, "position", "3-link position")]:
        T = targets(arm, task, N_BATCH, seed=1)
        q0 = np.full(arm.n, 0.3)
        for name in METHOD_NAMES:
            if name == "newton" and task == "position" and arm.n != 2:
                continue
            max_iter = 500 if name == "transpose" else 50
            t_b, res = timed(lambda: solve(arm, T, q0, method=name, tol=TOL, max_iter=max_iter))
            t_l, _ = timed(lambda: [solve(arm, t, q0, method=name, tol=TOL, max_iter=max_iter,
                                          history=False) for t in T[:N_LOOP]], repeats=1)
            it = res.iterations[res.success]
            med = f"{np.median(it):.0f}" if it.size else "-"
            p95 = f"{np.percentile(it, 95):.0f}" if it.size else "-"
            ub, ul = t_b / N_BATCH * 1e6, t_l / N_LOOP * 1e6
            print(f"{label:18s} {name:10s} {100 * res.success.mean():8.3f}% {med:>7s} {p95:>7s} "
                  f"{ub:11.1f} {ul:10.1f} {ul / ub:6.1f}")


def robust_table() -> bool:
    print(f"\nRobust mode: method='lm', restarts=8, seed=0, tol {TOL:g}, {N_ROBUST} targets per task")
    print(f"{'task':18s} {'closed form':>11s} {'success':>9s} {'failed':>7s} {'max attempts':>13s} "
          f"{'attempts>1':>10s} {'µs/target':>10s}")
    ok = True
    for arm, task, label in [(ARM2, "position", "2-link position"), (ARM3, "pose", "3-link pose"),
                             (ARM3, "position", "3-link position"), (ARM7, "position", "7-link position")]:
        T = targets(arm, task, N_ROBUST, seed=2026)
        for cf in (True, False):
            t, res = timed(lambda: solve(arm, T, np.full(arm.n, 0.3), method="lm", tol=TOL,
                                         restarts=8, seed=0, closed_form=cf), repeats=1)
            true = np.linalg.norm(arm.residual(res.q, T), axis=-1)
            success = res.success & (true <= TOL)
            ok &= bool(success.all())
            print(f"{label:18s} {str(cf):>11s} {100 * success.mean():8.3f}% {int((~success).sum()):7d} "
                  f"{int(res.attempts.max()):13d} {int((res.attempts > 1).sum()):10d} "
                  f"{t / N_ROBUST * 1e6:10.1f}")
    return ok


def rtb_comparison() -> None:
    state = ("installed here" if importlib.util.find_spec("roboticstoolbox") is not None
             else "not a course dependency")
    print(f"\nroboticstoolbox-python ({state}): the comparison with its C++ ik_LM is "
          "benchmarks/bench_rtb.py (own venv: python3 benchmarks/bench_rtb.py --setup, then "
          "python3 benchmarks/bench_rtb.py).")


def main() -> int:
    methods_table()
    ok = robust_table()
    rtb_comparison()
    if not QUICK and not ok:
        print("\nFAILED: the robust mode missed 100.000 % somewhere")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
