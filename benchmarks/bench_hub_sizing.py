"""Sizing a JupyterHub for the course: memory and CPU per student, per notebook.

Run: ``.venv/bin/python benchmarks/bench_hub_sizing.py [--repeat N] [NN ...]`` (or ``tools/course.py bench``);
about 3.5 minutes on 2 shared cores with the default 2 repeats (5 with --repeat 3).

A real JupyterHub (tests/hubkit.py: JupyterHub, configurable-http-proxy, SimpleLocalProcessSpawner)
starts one student's server, the course venv's ``jupyterhub-singleuser`` with JupyterLab. For
every notebook, ``--repeat`` times, the benchmark does what opening the notebook and "Run All"
does: it starts a fresh kernel through the server's REST API and runs the code cells in order
over the kernel's websocket, through the proxy and the single-user server (the same messages
JupyterLab sends), then shuts the kernel down. While it runs, the resident memory (RSS) of the
single-user server plus its kernel process tree is sampled every 20 ms.

Figures per notebook (medians over the repeats):

* ``wall s``: from starting the kernel to the last cell's reply;
* ``CPU s``: CPU seconds of the kernel (its start-up included) plus the server's during the run;
* ``peak MB``: the largest sampled RSS of server + kernel (what a per-student memory limit must hold);
* ``kernel MB``: the kernel's own peak.

In the last repeat the kernels are left running, as a student who never closes one leaves
them; "all notebooks open" is then the RSS of the server with every notebook's kernel.

Not measured here: the browser (it runs on the student's machine), slider drags after "Run All"
(a drag redraws one figure: milliseconds of CPU, no lasting memory), and a container's own
overhead (RSS counts shared libraries once per process, so the sums are on the safe side).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import threading
import time
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tools")]

import psutil     # noqa: E402  (a dependency of ipykernel, so in the course venv)
import websocket  # noqa: E402  (websocket-client, a dependency of jupyter_server)

import hubtools   # noqa: E402
from hubkit import LocalHub  # noqa: E402

MB = 1024 * 1024
USER = "student"


class Sampler(threading.Thread):
    """Peak RSS (bytes) of ``root`` plus its new descendants, and of those alone, every ``dt`` s.

    Descendants that ran already when the sampler was made (kernels left open) are not counted."""

    def __init__(self, root: psutil.Process, dt: float = 0.02):
        super().__init__(daemon=True)
        self.root, self.dt, self.peak, self.kernel_peak = root, dt, 0, 0
        self.old = {p.pid for p in root.children(recursive=True)}
        self._halt = threading.Event()

    def new(self) -> list[psutil.Process]:
        return [p for p in self.root.children(recursive=True) if p.pid not in self.old]

    def sample(self) -> tuple[int, int]:
        kids = 0
        for p in self.new():
            try:
                kids += p.memory_info().rss
            except psutil.NoSuchProcess:
                pass
        return self.root.memory_info().rss + kids, kids

    def run(self) -> None:
        while not self._halt.is_set():
            total, kids = self.sample()
            self.peak, self.kernel_peak = max(self.peak, total), max(self.kernel_peak, kids)
            self._halt.wait(self.dt)

    def stop(self) -> None:
        self._halt.set()
        self.join(timeout=5)
        total, kids = self.sample()
        self.peak, self.kernel_peak = max(self.peak, total), max(self.kernel_peak, kids)


def cpu_seconds(p: psutil.Process) -> float:
    t = p.cpu_times()
    return t.user + t.system


def code_cells(notebook: Path) -> list[tuple[str, bool]]:
    """(source, expected to raise) of every code cell."""
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    return [("".join(c["source"]), "raises-exception" in c.get("metadata", {}).get("tags", []))
            for c in nb["cells"] if c["cell_type"] == "code"]


def execute(ws, session: str, code: str, timeout: float = 300) -> dict:
    """Send one execute_request; return the execute_reply's content once the kernel is idle again."""
    msg_id = uuid.uuid4().hex
    ws.send(json.dumps({
        "header": {"msg_id": msg_id, "username": USER, "session": session, "msg_type": "execute_request",
                   "version": "5.3", "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())},
        "parent_header": {}, "metadata": {}, "channel": "shell", "buffers": [],
        "content": {"code": code, "silent": False, "store_history": True, "user_expressions": {},
                    "allow_stdin": False, "stop_on_error": True}}))
    reply, idle, deadline = None, False, time.monotonic() + timeout
    while reply is None or not idle:
        if time.monotonic() > deadline:
            raise RuntimeError(f"a cell did not finish within {timeout:.0f} s: {code[:80]!r}")
        raw = ws.recv()
        if not isinstance(raw, str):
            continue                                    # binary frames (widget buffers)
        msg = json.loads(raw)
        if msg.get("parent_header", {}).get("msg_id") != msg_id:
            continue
        if msg["channel"] == "shell" and msg["msg_type"] == "execute_reply":
            reply = msg["content"]
        elif msg["channel"] == "iopub" and msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            idle = True
    return reply


def run_notebook(hub: LocalHub, server_url: str, server: psutil.Process, notebook: Path, keep: bool) -> dict:
    """Open ``notebook`` in a fresh kernel and run all its cells; the figures of :mod:`this benchmark <__doc__>`."""
    cells = code_cells(notebook)
    api = server_url.replace(hub.base, "").rstrip("/") + "/api"
    sampler = Sampler(server)
    server_cpu0, t0 = cpu_seconds(server), time.monotonic()
    sampler.start()
    kernel = hub_request(hub, f"{api}/kernels", "POST", {"name": "python3", "path": f"notebooks/{notebook.name}"})
    ws_url = hub.base.replace("http://", "ws://") + f"{api}/kernels/{kernel['id']}/channels"
    ws = websocket.create_connection(ws_url, header=[f"Authorization: token {hub.token}"], timeout=300)
    try:
        session = uuid.uuid4().hex
        for code, raises in cells:
            content = execute(ws, session, code)
            if content["status"] == "error" and not raises:
                raise RuntimeError(f"{notebook.name}: {content['ename']}: {content['evalue']}")
        wall = time.monotonic() - t0
        sampler.stop()
        cpu = cpu_seconds(server) - server_cpu0 + sum(cpu_seconds(p) for p in sampler.new())
    finally:
        ws.close()
        sampler.stop()
    if not keep:
        hub_request(hub, f"{api}/kernels/{kernel['id']}", "DELETE")
        deadline = time.monotonic() + 20
        while sampler.new() and time.monotonic() < deadline:
            time.sleep(0.1)
    return {"wall": wall, "cpu": cpu, "peak": sampler.peak / MB, "kernel": sampler.kernel_peak / MB,
            "cells": len(cells)}


def hub_request(hub: LocalHub, path: str, method: str = "GET", data: dict | None = None):
    """A request to the single-user server through the proxy, with the hub service's token."""
    import urllib.request
    body = None if data is None else json.dumps(data).encode()
    req = urllib.request.Request(hub.base + path, method=method, data=body,
                                 headers={"Authorization": f"token {hub.token}", "Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=60) as r:
        text = r.read()
    return json.loads(text) if text else None


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2, help="runs of each notebook (medians); default 2")
    parser.add_argument("notebooks", nargs="*", help="notebook numbers (01 .. 09); default all")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat: must be at least 1")
    notebooks = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    if args.notebooks:
        notebooks = [nb for nb in notebooks if nb.name[:2] in args.notebooks]
    try:
        proxy = hubtools.ensure_proxy(ROOT)
    except RuntimeError as exc:
        print(f"bench_hub_sizing: {exc}", file=sys.stderr)
        return 1
    t_start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="ikcourse-sizing-") as tmp:
        home = Path(tmp) / "home" / USER
        student_copy = home / "notebooks"
        student_copy.mkdir(parents=True)
        for nb in notebooks:                             # the student's copy (what nbgitpuller would clone)
            (student_copy / nb.name).write_bytes(nb.read_bytes())
        hub = LocalHub(Path(tmp), proxy)
        try:
            hub.start()
            server_url = hub.spawn(USER)
            server = next(psutil.Process(p) for p in sorted(hub.pids)
                          if "jupyterhub-singleuser" in " ".join(psutil.Process(p).cmdline()))
            time.sleep(1.0)
            idle = server.memory_info().rss / MB
            runs: dict[str, list[dict]] = {nb.name: [] for nb in notebooks}
            for r in range(args.repeat):
                for nb in notebooks:
                    runs[nb.name].append(run_notebook(hub, server_url, server, nb, keep=r == args.repeat - 1))
            time.sleep(1.0)
            kernels = server.children(recursive=True)
            all_open = (server.memory_info().rss + sum(p.memory_info().rss for p in kernels)) / MB
            hub.remember()
        finally:
            left = hub.stop()
    if left:
        print(f"bench_hub_sizing: processes left running: {left}", file=sys.stderr)
    elapsed = time.monotonic() - t_start

    print(f"Hub sizing: one student's jupyterhub-singleuser (JupyterLab) + kernel, each notebook run top to "
          f"bottom in a fresh kernel; medians of {args.repeat} run(s); Python {sys.version.split()[0]}, "
          f"{psutil.cpu_count()} cores")
    print(f"{'notebook':<28} {'cells':>5} {'wall s':>7} {'CPU s':>6} {'peak MB':>8} {'kernel MB':>9}")
    med = {}
    for name, rs in runs.items():
        med[name] = {k: statistics.median(r[k] for r in rs) for k in ("wall", "cpu", "peak", "kernel")}
        m = med[name]
        print(f"{name:<28} {rs[0]['cells']:>5} {m['wall']:>7.1f} {m['cpu']:>6.1f} {m['peak']:>8.0f} {m['kernel']:>9.0f}")
    worst = max(med.values(), key=lambda m: m["peak"])
    print(f"idle single-user server (no kernel): {idle:.0f} MB")
    print(f"one notebook at a time, largest peak: {worst['peak']:.0f} MB "
          f"({next(n for n, m in med.items() if m is worst)})")
    print(f"all {len(notebooks)} notebooks open (server + {len(kernels)} kernels, after running them all): {all_open:.0f} MB")
    print(f"CPU for the whole course, top to bottom: {sum(m['cpu'] for m in med.values()):.0f} s; "
          f"largest per notebook {max(m['cpu'] for m in med.values()):.1f} s")
    print(f"benchmark time: {elapsed:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
