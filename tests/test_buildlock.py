"""tools/buildlock.py: the lock the test workers share for decks, PDFs and the nbgrader venv."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest

import buildlock

HOLDER = """
import sys, time
sys.path.insert(0, sys.argv[1])
import buildlock
with buildlock.exclusive(sys.argv[2]):
    print("held", flush=True)
    time.sleep(600)
"""


def test_a_second_holder_waits_for_the_first(tmp_path):
    lock, events = tmp_path / "x.lock", []

    def first():
        with buildlock.exclusive(lock):
            events.append("first in")
            time.sleep(0.5)
            events.append("first out")

    t = threading.Thread(target=first)
    t.start()
    while not events:
        time.sleep(0.01)
    with buildlock.exclusive(lock):               # another open of the file: it must wait
        events.append("second in")
    t.join()
    assert events == ["first in", "first out", "second in"]


def test_a_lock_held_by_another_process_times_out_and_dies_with_it(tmp_path):
    lock = tmp_path / "y.lock"
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(buildlock.Path(buildlock.__file__).parent), str(lock)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(TimeoutError, match="y.lock"):
            with buildlock.exclusive(lock, timeout=0.3):
                pass
    finally:
        holder.kill()                               # no clean release: the OS drops the lock
        holder.wait(timeout=30)
    start = time.monotonic()
    with buildlock.exclusive(lock, timeout=10):
        assert time.monotonic() - start < 5


def test_write_atomic_replaces_the_whole_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "deck.html"
    target.write_text("old")
    buildlock.write_atomic(target, "new deck\n")
    buildlock.write_atomic(tmp_path / "a.pdf", b"%PDF-1.7")
    assert target.read_text() == "new deck\n" and (tmp_path / "a.pdf").read_bytes() == b"%PDF-1.7"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.pdf", "deck.html"]


def test_spread_files_group_by_notebook_and_other_files_by_file():
    from types import SimpleNamespace

    import conftest

    def item(file, path=None):
        spec = None if path is None else SimpleNamespace(id=buildlock.Path(path).name)
        return SimpleNamespace(path=buildlock.Path("/r/tests") / file, callspec=spec)

    pdf_a = {conftest.xdist_group(item("test_pdf.py", "/r/notebooks/01_a.ipynb")) for _ in range(3)}
    pdf_b = conftest.xdist_group(item("test_pdf.py", "/r/notebooks/02_b.ipynb"))
    assert len(pdf_a) == 1 and pdf_b not in pdf_a                      # a notebook's PDF tests stay together
    assert conftest.xdist_group(item("test_pdf.py")) == "/r/tests/test_pdf.py"
    # a file with module fixtures (servers) keeps all its tests on one worker, parametrized or not
    assert conftest.xdist_group(item("test_browser.py", "/r/notebooks/01_a.ipynb")) == "/r/tests/test_browser.py"
