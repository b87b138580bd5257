"""Peak memory of the kernel per notebook: what one student's kernel needs on a hub.

Run: ``.venv/bin/python benchmarks/bench_kernel_memory.py [NN ...]`` (default: every
``notebooks/*.ipynb``); about 10 s per notebook on 2 shared cores.

Each notebook runs top to bottom in a fresh kernel (nbclient, as ``tools/nbtools.py execute``
does, in the notebook's folder). The stored notebook is never written: the benchmark executes
an in-memory copy, to which it appends one cell that asks the kernel for its own peak resident
memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``: exact, every page the process ever held,
however briefly). Where ``resource`` does not exist (Windows) that column is empty and only the
sampled figure is shown: the kernel process's RSS read every 10 ms with psutil (a dependency of
ipykernel, so in the course venv), which can miss a peak shorter than that.

Columns (MiB, as the README's hub sizing): ``peak`` = ru_maxrss (the goal is ≤ 200 for every
notebook), ``sampled`` = largest sampled RSS, ``end`` = RSS after the last cell (what a kernel
left open holds). Goal of issue 17: ``peak`` ≤ 200 MiB for every notebook.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import threading
import time
from pathlib import Path

import nbformat
import psutil
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]
MIB = 1024 * 1024
GOAL_MIB = 200.0

PEAK_CELL = """\
import sys as _sys
try:
    import resource as _resource
except ImportError:            # Windows
    _peak = -1
else:
    _peak = _resource.getrusage(_resource.RUSAGE_SELF).ru_maxrss
    _peak *= 1 if _sys.platform == "darwin" else 1024   # bytes on macOS, KiB on Linux
print(f"ikcourse-peak-bytes {_peak}")
"""


class RssSampler(threading.Thread):
    """Largest RSS (bytes) of one process, read every ``dt`` seconds until :meth:`stop`."""

    def __init__(self, pid: int, dt: float = 0.01) -> None:
        super().__init__(daemon=True)
        self.process, self.dt, self.peak, self.last = psutil.Process(pid), dt, 0, 0
        self._halt = threading.Event()

    def _sample(self) -> None:
        try:
            self.last = self.process.memory_info().rss
        except psutil.NoSuchProcess:
            return
        self.peak = max(self.peak, self.last)

    def run(self) -> None:
        while not self._halt.is_set():
            self._sample()
            self._halt.wait(self.dt)

    def stop(self) -> None:
        self._halt.set()
        self.join(timeout=5)
        self._sample()


def measure(path: Path, timeout: int = 600) -> dict:
    """Run ``path`` in a fresh kernel; peak (ru_maxrss), sampled peak and final RSS in bytes, wall s."""
    nb = nbformat.read(path, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(PEAK_CELL))
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3", record_timing=False,
                            resources={"metadata": {"path": str(path.parent)}})
    t0 = time.perf_counter()
    with client.setup_kernel(stderr=subprocess.DEVNULL):   # not the kernel's TCP notice per notebook
        pid = client.km.provisioner.process.pid
        sampler = RssSampler(pid)
        sampler.start()
        try:
            for index, cell in enumerate(nb.cells):
                client.execute_cell(cell, index)
        finally:
            sampler.stop()
    wall = time.perf_counter() - t0
    text = "".join(o.get("text", "") for o in nb.cells[-1].outputs if o.output_type == "stream")
    peak = int(text.split("ikcourse-peak-bytes")[1].split()[0])
    return {"peak": peak if peak > 0 else None, "sampled": sampler.peak, "end": sampler.last, "wall": wall}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="*", help="notebook numbers (e.g. 02 06) or paths; default: all")
    args = parser.parse_args()
    every = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    paths = [p for p in every if not args.notebooks or any(p.name.startswith(a) or str(p).endswith(a)
                                                             for a in args.notebooks)]
    print(f"kernel memory per notebook (MiB; fresh kernel each, Python {sys.version.split()[0]}); "
          f"goal: peak ≤ {GOAL_MIB:.0f}")
    print(f"{'notebook':<28} {'peak':>7} {'sampled':>8} {'end':>7} {'wall s':>7}  goal")
    worst = 0.0
    for path in paths:
        r = measure(path)
        peak = (r["peak"] or r["sampled"]) / MIB
        worst = max(worst, peak)
        shown = f"{r['peak'] / MIB:7.0f}" if r["peak"] else f"{'–':>7}"
        print(f"{path.stem:<28} {shown} {r['sampled'] / MIB:8.0f} {r['end'] / MIB:7.0f} {r['wall']:7.1f}  "
              f"{'met' if peak <= GOAL_MIB else 'NOT met'}", flush=True)
    print(f"largest peak {worst:.0f} MiB: goal {'met' if worst <= GOAL_MIB else 'NOT met'}")


if __name__ == "__main__":
    main()
