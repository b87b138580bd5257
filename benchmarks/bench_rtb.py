"""ikcourse's solvers against robotics-toolbox-python's C++ ``ik_LM``: same targets, same run, same judge.

roboticstoolbox-python (RTB) is **not** a course dependency: it lives in a benchmark-only venv,
``.venv-bench/`` (ignored by git), pinned by ``benchmarks/requirements-rtb.txt`` (the course's own
numpy pin, so both sides run on the same numpy). Make it once, then run the benchmark::

    python3 benchmarks/bench_rtb.py --setup      # makes .venv-bench/ (about 2 minutes)
    python3 benchmarks/bench_rtb.py              # runs itself in .venv-bench/ (about 30 s)

(``--setup`` is ``python -m venv .venv-bench``, ``pip install -r benchmarks/requirements-rtb.txt``
and ``pip install --no-deps -e .``.) Run by a Python without RTB (the course's ``.venv``, e.g.
from ``python3 tools/course.py bench``), the script hands over to ``.venv-bench/`` when it exists
and otherwise says how to make it and exits 0.

What is measured
----------------
* The arm: the lecture's 3-link planar arm, L = (2, 1, 1), pose task (x, y, φ). In RTB the same
  arm is ``ETS([Rz(), tx(2), Rz(), tx(1), Rz(), tx(1)])``; before timing, its FK is checked to
  equal ``PlanarArm.pose`` on random configurations (x, y, and φ through the rotation matrix).
* Targets: ``N`` poses ``PlanarArm.pose(θ)``, θ uniform in [−π, π)³ (``default_rng(0)``); every
  solver starts from θ0 = 0.3 rad on every joint.
* One judge for every solver's answers: ``‖PlanarArm.residual(q, target)‖ ≤ TOL`` (angle error
  wrapped), TOL = 1e-10. Each solver is asked for the same accuracy in its own terms: ikcourse
  ``tol=TOL``; RTB stops when ``E = ½ eᵀe < tol``, so it gets ``tol = ½ TOL²`` (its e is the
  position error and the angle-axis rotation error, i.e. the same 3 numbers for this arm).
* Solvers: ikcourse Newton, LM single start, robust mode (LM, ``restarts=8, seed=0``) — each one
  batched ``solve`` call for all N targets, default ``max_iter`` (50 per attempt); RTB
  ``ets.ik_LM(T, q0, tol, slimit=1)`` — one search of its default ``ilimit=30`` iterations,
  Chan's damping, its defaults otherwise — called once per target (RTB has no batch call), and,
  for reference, with its default ``slimit=100`` random restarts. The closed form
  (``PlanarArm.closed_form``, both branches) is printed as the floor.
* Timing: ``REPEATS`` rounds, interleaved (each round runs every solver once, in turn); the
  medians are printed, with each solver's µs per target and its ratio to RTB ``ik_LM`` (single
  search) measured in this same run. Goals (issue 17): Newton ≤ 0.2×, LM single start ≤ 0.3×
  with success ≥ RTB's, robust ≤ 0.3× at 100 %.

Figures are medians of this one run on a shared machine: absolute times vary between runs,
ratios much less. ``--quick`` uses 500 targets and 3 rounds, ``--targets N`` N targets (the
batched solvers pay a fixed cost per iteration, RTB a cost per target: their ratio falls as
N grows, so compare at the same N; the issue's figures are for 2000).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCH_VENV = ROOT / ".venv-bench"
REQUIREMENTS = ROOT / "benchmarks" / "requirements-rtb.txt"

QUICK = "--quick" in sys.argv
N = 500 if QUICK else 2_000
if "--targets" in sys.argv:          # more targets: the batched solvers' fixed costs weigh less
    N = int(sys.argv[sys.argv.index("--targets") + 1])
REPEATS = 3 if QUICK else 7
TOL = 1e-10
LENGTHS = (2.0, 1.0, 1.0)
Q0 = 0.3
GOALS = {"newton": 0.2, "lm": 0.3, "robust": 0.3}


def venv_python(venv: Path) -> Path:
    """The interpreter of a venv, on Windows and elsewhere."""
    return venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def setup() -> int:
    """Make ``.venv-bench/``: RTB and its pinned dependencies, and this checkout's ikcourse."""
    if not venv_python(BENCH_VENV).exists():
        print(f"making {BENCH_VENV} ...", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(BENCH_VENV)], check=True)
    python = str(venv_python(BENCH_VENV))
    print(f"installing {REQUIREMENTS.name} and ikcourse (editable) into it ...", flush=True)
    for args in (["-r", str(REQUIREMENTS)], ["--no-deps", "-e", str(ROOT)]):
        subprocess.run([python, "-m", "pip", "install", "--disable-pip-version-check", "--quiet",
                        *args], check=True)
    print(f"done: run  {Path(sys.executable).name} benchmarks/bench_rtb.py")
    return 0


def hand_over() -> int:
    """Run this script in ``.venv-bench/`` when this Python has no RTB (or say how to make it)."""
    python = venv_python(BENCH_VENV)
    if python.exists() and Path(sys.prefix).resolve() != BENCH_VENV.resolve():
        return subprocess.run([str(python), str(Path(__file__).resolve()), *sys.argv[1:]]).returncode
    print("roboticstoolbox-python is not installed here (it is not a course dependency): "
          "RTB benchmark skipped. Make its venv with  python3 benchmarks/bench_rtb.py --setup")
    return 0


# ---------------------------------------------------------------------------- the benchmark
def rtb_arm():
    """The lecture's 3-link arm as an RTB elementary transform sequence (C++ kinematics)."""
    from roboticstoolbox import ET
    ets = ET.Rz()
    for i, length in enumerate(LENGTHS):
        ets = ets * ET.tx(length) if i == 0 else ets * ET.Rz() * ET.tx(length)
    return ets


def se3(pose):
    """(N, 3) planar poses (x, y, φ) → (N, 4, 4) homogeneous transforms."""
    import numpy as np
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    T = np.zeros((pose.shape[0], 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
    T[:, 0, 3], T[:, 1, 3], T[:, 2, 2], T[:, 3, 3] = pose[:, 0], pose[:, 1], 1.0, 1.0
    return T


def check_fk(arm, ets, count: int = 1_000) -> float:
    """Largest difference between RTB's FK and ``PlanarArm.pose`` on random configurations."""
    import numpy as np
    from ikcourse import wrap_angle
    q = np.random.default_rng(123).uniform(-2 * np.pi, 2 * np.pi, (count, arm.n))
    ours = arm.pose(q)
    worst = 0.0
    for qi, p in zip(q, ours):
        T = np.asarray(ets.eval(qi))
        phi = np.arctan2(T[1, 0], T[0, 0])
        diff = [T[0, 3] - p[0], T[1, 3] - p[1], T[2, 3], wrap_angle(phi - p[2]),
                T[2, 2] - 1.0, T[0, 2], T[1, 2], T[2, 0], T[2, 1]]
        worst = max(worst, float(np.max(np.abs(diff))))
    return worst


def main() -> int:
    import statistics
    import time

    import numpy as np

    from ikcourse import PlanarArm, solve

    arm = PlanarArm(list(LENGTHS))
    ets = rtb_arm()
    print(f"load average when starting: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"
          if hasattr(os, "getloadavg") else "")
    worst = check_fk(arm, ets)
    print(f"RTB arm: {ets}   FK vs PlanarArm.pose on 1000 random q: max difference {worst:.1e}")
    if worst > 1e-12:
        print("FAILED: the RTB arm is not the course's arm")
        return 1

    q_true = np.random.default_rng(0).uniform(-np.pi, np.pi, (N, arm.n))
    targets = arm.pose(q_true)
    Tep = se3(targets)
    q0 = np.full(arm.n, Q0)
    rtb_tol = 0.5 * TOL ** 2

    def rtb(slimit: int):
        def run():
            return np.array([ets.ik_LM(T, q0=q0, tol=rtb_tol, slimit=slimit).q for T in Tep])
        return run

    solvers = {
        "newton": ("ikcourse Newton", lambda: solve(arm, targets, q0, method="newton", tol=TOL).q),
        "lm": ("ikcourse LM, single start", lambda: solve(arm, targets, q0, method="lm", tol=TOL).q),
        "robust": ("ikcourse robust (LM, 8 restarts, seed 0)",
                   lambda: solve(arm, targets, q0, method="lm", tol=TOL, restarts=8, seed=0).q),
        "rtb": ("RTB ik_LM (C++), slimit=1", rtb(1)),
        "rtb100": ("RTB ik_LM (C++), slimit=100 (default)", rtb(100)),
        "closed": ("closed form, both branches (floor)",
                   lambda: arm.closed_form(targets, "pose")[0][:, 0]),
    }
    times = {key: [] for key in solvers}
    answers = {}
    for key, (_, fn) in solvers.items():    # warm up, and the answers judged below
        answers[key] = fn()
    for _ in range(REPEATS):
        for key, (_, fn) in solvers.items():
            t0 = time.perf_counter()
            fn()
            times[key].append(time.perf_counter() - t0)

    def judged(q):
        return np.linalg.norm(arm.residual(q, targets, "pose"), axis=-1) <= TOL

    us = {key: 1e6 * statistics.median(t) / N for key, t in times.items()}
    success = {key: float(judged(answers[key]).mean()) for key in solvers}
    ref = us["rtb"]
    print(f"\n{N} targets PlanarArm.pose(uniform θ), 3-link pose task, start θ = {Q0} rad on every "
          f"joint; judge ‖residual‖ ≤ {TOL:g}; median of {REPEATS} interleaved rounds")
    print(f"{'solver':42s} {'µs/target':>10s} {'success':>9s} {'× RTB ik_LM':>12s} {'goal':>14s}")
    for key, (label, _) in solvers.items():
        goal = ""
        if key in GOALS:
            ok = us[key] <= GOALS[key] * ref
            if key == "lm":
                ok &= success[key] >= success["rtb"]
            if key == "robust":
                ok &= success[key] == 1.0
            extra = {"lm": ", ≥ RTB", "robust": ", 100%"}.get(key, "")
            goal = f"≤{GOALS[key]}×{extra} {'met' if ok else 'NOT met'}"
        print(f"{label:42s} {us[key]:10.2f} {100 * success[key]:8.2f}% {us[key] / ref:12.3f} {goal:>14s}")
    return 0


if __name__ == "__main__":
    if "--setup" in sys.argv:
        raise SystemExit(setup())
    if importlib.util.find_spec("roboticstoolbox") is None or importlib.util.find_spec("ikcourse") is None:
        raise SystemExit(hand_over())
    raise SystemExit(main())
