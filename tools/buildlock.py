"""One build folder, several processes: a lock file, and files replaced whole.

The test suite's two pytest-xdist workers both build decks (tools/slides.py) and PDFs
(tools/pdf.py) into ``build/``: a deck or a PDF is built under :func:`exclusive` (the other
process waits, then finds it built), and written with :func:`write_atomic`, so a browser in the
other process never reads half a file. The lock is the operating system's (``flock`` on
POSIX, ``msvcrt.locking`` on Windows): it is released when its process ends, however it ends,
so a crashed build leaves no stale lock behind.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator
from pathlib import Path

if os.name == "nt":                      # pragma: no cover - exercised on Windows only
    import msvcrt

    def _try_lock(handle) -> bool:
        handle.seek(0)
        try:
            msvcrt.locking(handle.fileno(), msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True

    def _unlock(handle) -> None:
        handle.seek(0)
        msvcrt.locking(handle.fileno(), msvcrt.LK_UNLCK, 1)
else:
    import fcntl

    def _try_lock(handle) -> bool:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True

    def _unlock(handle) -> None:
        fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


@contextlib.contextmanager
def exclusive(path: Path, timeout: float = 1800.0, poll: float = 0.1) -> Iterator[None]:
    """Hold the lock file ``path`` (created if missing) for the ``with`` block.

    Waits while another process (or another open of the same file) holds it; raises
    ``TimeoutError`` naming the file after ``timeout`` seconds.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    deadline = time.monotonic() + timeout
    with open(path, "a+b") as handle:
        while not _try_lock(handle):
            if time.monotonic() > deadline:
                raise TimeoutError(f"{path} has been held by another process for over {timeout:.0f} s")
            time.sleep(poll)
        try:
            yield
        finally:
            _unlock(handle)


def temporary_beside(path: Path) -> Path:
    """A file name next to ``path`` that no other process uses (for :func:`replace_with`)."""
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def replace_with(path: Path, temporary: Path) -> Path:
    """Put the finished ``temporary`` in place of ``path`` in one step (``os.replace``)."""
    os.replace(temporary, path)
    return Path(path)


def write_atomic(path: Path, data: str | bytes, encoding: str = "utf-8") -> Path:
    """Write ``data`` to ``path`` so that a reader sees the old file or the new one, never half."""
    tmp = temporary_beside(path)
    if isinstance(data, str):
        tmp.write_text(data, encoding=encoding)
    else:
        tmp.write_bytes(data)
    return replace_with(path, tmp)
