"""Notebook maintenance for ikcourse: execute in place, and check hygiene.

Usage (from the repository root, inside the course's venv)::

    python tools/nbtools.py execute [NOTEBOOK ...]   # re-run in a fresh kernel, store outputs
    python tools/nbtools.py check   [NOTEBOOK ...]   # report hygiene problems, exit 1 if any

With no notebook given, every ``notebooks/*.ipynb`` is used.

Executing is deterministic: each notebook runs top to bottom in a fresh kernel with its
own folder as working directory; widget state is stored (so static HTML shows the
widgets) and the random widget model ids are renamed in order of appearance, so running
twice gives byte-identical files.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import sys
import uuid
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_GLOB = "notebooks/*.ipynb"
SLIDE_TYPES = {"slide", "subslide", "fragment", "skip", "notes", "-"}
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
IGNORE_TAG = "nbval-ignore-output"
#: PNG metadata key written by ikcourse.plotting.sharp_figures for axes without labels.
UNLABELLED_KEY = "ikcourse_unlabelled_axes"
# Paths of this machine that must never reach a stored output.
MACHINE_PATH = re.compile(r"(/work/|/root/|/home/|/tmp/|/usr/|/opt/|site-packages|[A-Za-z]:\\\\)")


def notebook_paths(args: list[str] | None = None) -> list[Path]:
    """The notebooks named in ``args``, or all of ``notebooks/*.ipynb``."""
    if args:
        return [Path(a).resolve() for a in args]
    return sorted(ROOT.glob(NOTEBOOK_GLOB))


# ---------------------------------------------------------------------------- execute
def _stable_widget_ids(nb, seed: str) -> str:
    """Serialize ``nb`` with its random widget model ids renamed to fixed ones.

    Ids are numbered in a deterministic walk: the widgets displayed in outputs, in
    cell order, each followed depth-first by the models its state refers to.
    """
    text = nbformat.writes(nb)
    state = nb.metadata.get("widgets", {}).get("application/vnd.jupyter.widget-state+json", {})
    state = state.get("state", {})
    order: list[str] = []

    def visit(model_id: str) -> None:
        if model_id in order:
            return
        order.append(model_id)
        for ref in re.findall(r"IPY_MODEL_([0-9a-f]{32})", json.dumps(state.get(model_id, {}), sort_keys=True)):
            visit(ref)

    for cell in nb.cells:
        for out in cell.get("outputs", []):
            model = out.get("data", {}).get(WIDGET_MIME)
            if model:
                visit(model["model_id"])
    for model_id in sorted(state, key=lambda k: json.dumps(state[k], sort_keys=True)):
        visit(model_id)
    for i, old in enumerate(order):
        new = uuid.UUID(hashlib.sha1(f"{seed}:{i}".encode()).hexdigest()[:32]).hex
        text = text.replace(old, new)
    # re-serialize so the renamed keys are sorted again (nbformat's own layout)
    return json.dumps(json.loads(text), indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def reproducible_env() -> dict[str, str]:
    """Environment for kernels whose outputs are stored: the same floating-point code paths on
    every x86-64 machine with AVX2 (where the course's stored outputs are made and checked).

    numpy picks SIMD loops by CPU (AVX-512 machines take other paths for sums and
    transcendental functions than AVX2 ones) and OpenBLAS picks kernels by CPU; either changes
    the last bits of results, and iterations that start near a singularity or a basin boundary
    amplify them into different counts (a success rate of 95.35 % against 95.40 %). Kernels
    that execute notebooks for storing or checking therefore use numpy's AVX2 level at most,
    OpenBLAS's Haswell kernels and one BLAS thread. Students' kernels are not affected.
    """
    import platform
    env = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    if platform.machine().lower() in ("x86_64", "amd64"):
        from numpy._core._multiarray_umath import __cpu_features__
        if __cpu_features__.get("AVX2") and __cpu_features__.get("FMA3"):
            env["NPY_DISABLE_CPU_FEATURES"] = "X86_V4 AVX512_ICL AVX512_SPR"
            env["OPENBLAS_CORETYPE"] = "Haswell"
    return env


def execute(path: Path, output: Path | None = None, timeout: int = 600, allow_errors: bool = False) -> Path:
    """Execute ``path`` top to bottom in a fresh kernel and write it (in place by default)."""
    nb = nbformat.read(path, as_version=4)
    return execute_node(nb, path.name, path.parent, output or path, timeout, allow_errors)


def execute_node(nb, name: str, cwd: Path, output: Path, timeout: int = 600,
                 allow_errors: bool = False) -> Path:
    """Execute notebook ``nb`` (called ``name``) with the kernel in ``cwd``; write it to ``output``.

    ``allow_errors``: a cell that raises stores its error and execution goes on (what a test
    that reports each cell wants); otherwise nbclient stops at the first error and raises.
    """
    from nbclient import NotebookClient

    client = NotebookClient(nb, timeout=timeout, kernel_name="python3", store_widget_state=True, record_timing=False,
                            allow_errors=allow_errors, resources={"metadata": {"path": str(cwd)}})
    client.execute(env={**os.environ, **reproducible_env()})
    coalesce_streams(nb)
    normalise_metadata(nb)
    if not _has_widgets(nb):
        nb.metadata.pop("widgets", None)
    output.write_text(_stable_widget_ids(nb, Path(name).stem), encoding="utf-8")
    return output


def normalise_metadata(nb) -> None:
    """Drop what only says which interpreter ran the notebook, in place.

    The kernel reports ``language_info.version`` (e.g. "3.11.7"); the course supports
    Python 3.11-3.13, and a notebook executed under any of them must be the same file.
    JupyterLab fills the field in again when a student saves; nothing reads it.
    """
    nb.metadata.get("language_info", {}).pop("version", None)


def coalesce_streams(nb) -> None:
    """Merge consecutive stdout (or stderr) outputs of a cell into one, in place.

    How a kernel batches a cell's prints into stream messages depends on timing (a loop
    that prints under load arrives in more pieces), so without this two executions can
    store different splits of the same text.
    """
    for cell in nb.cells:
        merged = []
        for out in cell.get("outputs", []):
            if (merged and out.output_type == "stream" and merged[-1].output_type == "stream"
                    and merged[-1].name == out.name):
                merged[-1].text += out.text
            else:
                merged.append(out)
        if cell.cell_type == "code":
            cell.outputs = merged


def _has_widgets(nb) -> bool:
    return any(WIDGET_MIME in o.get("data", {}) for c in nb.cells if c.cell_type == "code"
               for o in c.get("outputs", []))


# ---------------------------------------------------------------------------- hygiene
def hygiene_problems(path: Path) -> list[str]:
    """Everything wrong with a notebook's stored state, as readable lines (empty if clean).

    Checked: valid nbformat; a kernelspec; slideshow metadata on every cell; every code
    cell executed with stored outputs; execution counts 1..n in order; no stored error;
    no machine path in any output; ``nbval-ignore-output`` only on cells that display a
    widget (the only outputs nbval cannot compare); every stored matplotlib figure made by
    ``ikcourse.plotting.sharp_figures`` (150 dpi, with display size) and with every axis that
    shows ticks labelled (the formatter inspects the live figure while the notebook executes and
    records unlabelled axes in the PNG metadata; a stored PNG alone could not say).
    """
    problems: list[str] = []
    try:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
    except Exception as exc:
        return [f"not a valid notebook: {exc}"]
    if "kernelspec" not in nb.metadata:
        problems.append("no kernelspec in the notebook metadata (JupyterLab would ask for a kernel)")
    counts = []
    for i, cell in enumerate(nb.cells):
        where = f"cell {i} ({cell.cell_type})"
        slide = cell.metadata.get("slideshow", {}).get("slide_type")
        if slide not in SLIDE_TYPES:
            problems.append(f"{where}: no slideshow slide_type (got {slide!r})")
        if cell.cell_type != "code":
            continue
        counts.append(cell.execution_count)
        outputs = cell.get("outputs", [])
        if cell.execution_count is None:
            problems.append(f"{where}: not executed (no execution count)")
        if not outputs:
            problems.append(f"{where}: no stored output, so nbval would check nothing here")
        for out in outputs:
            if out.output_type == "error":
                problems.append(f"{where}: stored error {out.get('ename')}: {out.get('evalue')}")
            text = json.dumps({k: v for k, v in out.items() if k != "data"}) + json.dumps(
                {k: v for k, v in out.get("data", {}).items() if not k.startswith("image/")})
            png_meta = out.get("metadata", {}).get("image/png", {})
            if UNLABELLED_KEY in png_meta:
                problems.append(f"{where}: figure with unlabelled axes ({'; '.join(png_meta[UNLABELLED_KEY])}): "
                                "label every axis, with its unit")
            is_figure = str(out.get("data", {}).get("text/plain", "")).startswith("<Figure size")
            if is_figure and "image/png" in out.get("data", {}) and "width" not in png_meta:
                problems.append(f"{where}: figure stored at the default resolution; call "
                                "ikcourse.plotting.sharp_figures() in the import cell")
            if MACHINE_PATH.search(text):
                problems.append(f"{where}: machine path in output: {MACHINE_PATH.search(text).group(0)!r}")
        tags = cell.metadata.get("tags", [])
        if IGNORE_TAG in tags and not any(WIDGET_MIME in o.get("data", {}) for o in outputs):
            problems.append(f"{where}: tagged {IGNORE_TAG} but displays no widget")
    if counts and counts != list(range(1, len(counts) + 1)):
        problems.append(f"execution counts are {counts}, not 1..{len(counts)} in order "
                        "(run top to bottom in a fresh kernel: python tools/nbtools.py execute)")
    return problems


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in {"execute", "check"}:
        print(__doc__)
        return 2
    command, paths = argv[0], notebook_paths(argv[1:])
    bad = 0
    for p in paths:
        rel = p.relative_to(ROOT) if p.is_relative_to(ROOT) else p
        if command == "execute":
            print(f"executing {rel} ...", flush=True)
            execute(p)
        problems = hygiene_problems(p)
        bad += bool(problems)
        for line in problems:
            print(f"{rel}: {line}")
    if command == "check":
        print(f"{len(paths) - bad} of {len(paths)} notebooks clean")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
