"""Each notebook executed once per test run; nbval's strict comparison made against that one run.

Several checks need a fresh execution of a notebook: nbval (strict: every code cell's outputs
against the stored ones), the freshness check (the stored file is byte-identical to a fresh
execution) and, for the solutions copies, the exercise verdicts. Executing a notebook costs
seconds and a kernel, so a run executes each one **once** and every check reads that result.

``ExecutionStore`` keeps the executed notebooks of one test run in
``build/executions/<python>/<run id>/``. The key is the notebook's code (every code cell's source
and tags, and the kernelspec), not its stored outputs, so a copy with an edited output (the proof
that the check can fail, a copy with the same name) reads the same execution. The first worker that asks executes
(``nbtools.execute``, cell errors kept as outputs); the other pytest-xdist workers wait for the file.
The run id comes from the environment (``IKCOURSE_RUN_ID``), set once by the process that starts
the run, so xdist's workers and the nested pytest runs of the tests share one store.

The pytest side (``install``, called from tests/conftest.py when ``--nbval`` is given): notebooks
are collected by nbval's own collector, one item per code cell with nbval's options (tags and
comments), sanitize patterns and output comparison (``IPyNbCell.compare_outputs``); only where the
outputs come from differs: the stored execution instead of a kernel that the item drives itself.
A cell whose execution raised fails unless it is tagged ``raises-exception``, as in nbval.
``pytest notebooks/06_newton_raphson.ipynb`` (a notebook named alone, so tests/conftest.py is not
loaded) runs nbval the usual way, with its own kernel.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import shutil
import sys
import time
import traceback
import uuid
from pathlib import Path

import nbformat

import nbtools

ROOT = nbtools.ROOT
RUN_ID_ENV = "IKCOURSE_RUN_ID"
#: executed notebooks of earlier runs older than this are removed when a run starts
STALE_SECONDS = 6 * 3600
WAIT_SECONDS = 1200


def code_key(nb, name: str, variant: str = "") -> str:
    """What the executed file of ``nb`` depends on: its code cells (source and tags), kernelspec
    and file name (which seeds the stable widget ids, see ``nbtools.execute``)."""
    digest = hashlib.sha256(f"{variant}\0{name}".encode())
    digest.update(json.dumps(nb.metadata.get("kernelspec", {}), sort_keys=True).encode())
    for cell in nb.cells:
        if cell.cell_type == "code":
            digest.update(b"\0cell\0" + cell.source.encode("utf-8"))
            digest.update(json.dumps(sorted(cell.metadata.get("tags", []))).encode())
    return digest.hexdigest()[:20]


def python_tag() -> str:
    return f"py{sys.version_info[0]}.{sys.version_info[1]}"


_OWNER = False     # this process made the run id (so it removes the store at the end)


def run_id() -> str:
    """This run's id: from the environment, else a new one (put in the environment for children)."""
    global _OWNER
    rid = os.environ.get(RUN_ID_ENV)
    if not rid:
        rid = os.environ[RUN_ID_ENV] = uuid.uuid4().hex[:12]
        _OWNER = True
    return rid


class ExecutionStore:
    """The executed notebooks of one test run, shared by processes through files and lock files."""

    def __init__(self, root: Path | None = None, rid: str | None = None) -> None:
        self.base = root or ROOT / "build" / "executions" / python_tag()
        self.dir = self.base / (rid or run_id())

    def clean_stale(self) -> None:
        """Remove what earlier runs left (their folders, after STALE_SECONDS)."""
        if not self.base.is_dir():
            return
        now = time.time()
        for old in self.base.iterdir():
            if old != self.dir and now - old.stat().st_mtime > STALE_SECONDS:
                shutil.rmtree(old, ignore_errors=True)

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)

    def executed(self, nb, name: str, cwd: Path, variant: str = "") -> Path:
        """Path of the executed ``nb`` (executed now by this process, or earlier by another).

        ``name`` names the file (``06_newton_raphson.ipynb``); the kernel runs in ``cwd``. Cell
        errors are stored as outputs; an execution that could not finish (kernel died, timeout)
        raises RuntimeError here and in every process that asks for it.
        """
        key = code_key(nb, name, variant)
        folder = self.dir / key
        done, failed, lock = folder / name, folder / "failed.txt", folder / "lock"
        folder.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return self._wait(done, failed, name)
        os.close(fd)
        try:
            nbtools.execute_node(nb, name, cwd, folder / f"{name}.part", allow_errors=True)
            os.replace(folder / f"{name}.part", done)
        except BaseException:
            failed.write_text(traceback.format_exc(), encoding="utf-8")
            raise
        return done

    @staticmethod
    def _wait(done: Path, failed: Path, name: str) -> Path:
        deadline = time.monotonic() + WAIT_SECONDS
        while time.monotonic() < deadline:
            if done.exists():
                return done
            if failed.exists():
                raise RuntimeError(f"executing {name} failed (in another test process):\n"
                                   + failed.read_text(encoding="utf-8")[-3000:])
            time.sleep(0.1)
        raise RuntimeError(f"{name} was not executed within {WAIT_SECONDS} s by the process that took it")


_STORE: ExecutionStore | None = None


def store() -> ExecutionStore:
    global _STORE
    if _STORE is None or _STORE.dir.name != run_id():
        _STORE = ExecutionStore()
    return _STORE


def executed_notebook(path: Path):
    """The one execution of the notebook at ``path`` in this run (an nbformat node)."""
    nb = nbformat.read(path, as_version=4)
    out = store().executed(nb, path.name, path.parent)
    return nbformat.read(out, as_version=4)


def executed_path(path: Path) -> Path:
    """File of the one execution of ``path`` in this run (bytes as ``nbtools.execute`` writes them)."""
    nb = nbformat.read(path, as_version=4)
    return store().executed(nb, path.name, path.parent)


def executed_solutions_path(path: Path) -> Path:
    """File of the one execution of ``path``'s solutions copy in this run (kernel in ``path``'s folder)."""
    import solutions
    nb = solutions.solution_copy(nbformat.read(path, as_version=4), path.name)
    return store().executed(nb, path.name, path.parent, variant="solutions")


# ---------------------------------------------------------------------------- pytest side
def install(config) -> None:
    """Collect notebooks with nbval's items fed from the store (called when ``--nbval`` is on)."""
    config.option.nbval = False          # nbval's own collector stands aside ...
    config.pluginmanager.register(_Plugin(), "ikcourse-nbonce")    # ... for this one
    if not hasattr(config, "workerinput"):       # the process that starts the run
        run_id()
        store().clean_stale()


class _Plugin:
    def pytest_collect_file(self, file_path, parent):
        if file_path.suffix == ".ipynb" and not file_path.name.startswith("."):
            return _once_classes()[0].from_parent(parent, path=file_path)
        return None

    def pytest_unconfigure(self, config):
        if _OWNER and os.environ.get("IKCOURSE_KEEP_EXECUTIONS") is None:
            store().remove()


_CLASSES: tuple | None = None


def _once_classes():
    """nbval's collector and item, with outputs from the store (built lazily: nbval imported here)."""
    global _CLASSES
    if _CLASSES is not None:
        return _CLASSES
    import pytest
    from nbval.plugin import IPyNbCell, IPyNbFile, coalesce_streams

    class OnceNbFile(IPyNbFile):
        """nbval's notebook collector; its setup reads the one execution instead of starting a kernel."""

        def setup(self):
            self.setup_sanitize_files()
            executed = executed_notebook(Path(self.path))
            self.executed_cells = [c for c in executed.cells if c.cell_type == "code"]

        def collect(self):
            for item in super().collect():
                yield OnceNbCell.from_parent(self, name=item.name, cell_num=item.cell_num,
                                             cell=item.cell, options=item.options)

        def teardown(self):
            pass

    class OnceNbCell(IPyNbCell):
        """nbval's cell item: same options and comparison; outputs from the one execution."""

        def runtest(self):
            if self.options["skip"]:
                pytest.skip()
            outs = [copy.deepcopy(o) for o in self.parent.executed_cells[self.cell_num].outputs]
            self.test_outputs = outs
            for out in outs:
                if out.output_type == "error" and not self.options["check_exception"]:
                    self.raise_cell_error("Cell execution caused an exception",
                                          "\n" + "\n".join(out.get("traceback", [])))
            outs[:] = coalesce_streams(outs)
            unrun = self.cell.execution_count is None
            if unrun and self.cell.outputs:
                self.raise_cell_error("Unrun reference cell has outputs")
            if self.options["check"] and not unrun:
                if not self.compare_outputs(outs, coalesce_streams(copy.deepcopy(self.cell.outputs))):
                    self.raise_cell_error("Cell outputs differ", "\n".join(self.comparison_traceback))

    _CLASSES = (OnceNbFile, OnceNbCell)
    return _CLASSES


def pytest_configure(config):
    """Loaded as a plugin (``pytest -p nbonce``, tools/ on the path): the same as tests/conftest.py."""
    if config.getoption("nbval", False) and not config.getoption("nbval_lax", False):
        install(config)
