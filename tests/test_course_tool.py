"""The entry point ``tools/course.py``: every failure a user meets is one line, nothing of theirs is touched.

Real interpreters, real venvs, real JupyterLab servers on 127.0.0.1 (stopped by PID); the
tests marked ``once`` make venvs or start servers and run only in the main pass.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

import courselib

ROOT = Path(__file__).resolve().parents[1]
COURSE = ROOT / "tools" / "course.py"
PYENV = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"


def course(*args: str, env: dict | None = None, cwd: Path | None = None, python: str = sys.executable,
           timeout: float = 900) -> subprocess.CompletedProcess:
    return subprocess.run([python, str(COURSE), *args], capture_output=True, text=True, timeout=timeout,
                          env=env or os.environ.copy(), cwd=cwd or ROOT)


def assert_one_line(proc: subprocess.CompletedProcess, *needles: str) -> str:
    """A failure the user can fix: non-zero exit, one ``ikcourse:`` line naming it, no traceback."""
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0, text
    assert "Traceback" not in text, text
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert lines and len(lines[-1]) > 40, text
    for needle in needles:
        assert needle in lines[-1], lines[-1]
    return lines[-1]


# ---------------------------------------------------------------------------- no venv made
def test_usage_and_unknown_command():
    proc = course()
    assert proc.returncode == 2 and "tools/course.py lab" in proc.stdout and "py tools\\course.py" in proc.stdout
    assert_one_line(course("frobnicate"), "unknown command 'frobnicate'")


OLD = sorted(PYENV.glob("[23].*/bin/python[23].*[0-9]"))
OLD = [p for p in OLD if re.fullmatch(r"python(2\.\d+|3\.([0-9]|10))", p.name)]


@pytest.mark.skipif(not OLD, reason="no Python older than 3.11 is installed here (pyenv)")
@pytest.mark.parametrize("python", OLD, ids=lambda p: p.name)
def test_an_old_python_gets_one_line_naming_the_supported_ones(python, tmp_path):
    proc = course("lab", python=str(python), cwd=tmp_path, timeout=60)
    line = assert_one_line(proc, "ikcourse needs Python 3.11, 3.12, 3.13, 3.14")
    assert "py -3.13" in line and proc.stdout == ""
    assert not (ROOT / "nonexistent").exists()


def test_without_venv_module_one_line_and_no_half_made_venv(tmp_path):
    """Debian without python3-venv: ensurepip cannot be imported (simulated on PYTHONPATH)."""
    fake = tmp_path / "fake"
    (fake / "ensurepip").mkdir(parents=True)
    (fake / "ensurepip" / "__init__.py").write_text("raise ImportError('ensurepip is disabled (simulated)')\n")
    venv = tmp_path / "venv"
    env = {**os.environ, "PYTHONPATH": str(fake), "IKCOURSE_VENV": str(venv)}
    assert_one_line(course("setup", env=env, timeout=120), "venv", "apt install python3.")
    assert not venv.exists()


# ---------------------------------------------------------------------------- venvs
@pytest.mark.once
def test_no_network_at_setup_is_one_line(tmp_path):
    venv = tmp_path / "venv"
    env = {**os.environ, "IKCOURSE_VENV": str(venv), "PIP_CONFIG_FILE": os.devnull,
           "PIP_INDEX_URL": "http://127.0.0.1:9/simple", "PIP_EXTRA_INDEX_URL": "", "PIP_FIND_LINKS": "",
           "PIP_NO_CACHE_DIR": "1", "PIP_RETRIES": "0", "PIP_TIMEOUT": "3"}
    t0 = time.monotonic()
    line = assert_one_line(course("setup", env=env, timeout=600), "could not install environment.txt", "no network?")
    assert time.monotonic() - t0 < 300, line
    assert not (venv / courselib.STAMP).exists()      # a failed install is tried again next time


def _copy_repository(dest: Path) -> Path:
    ignore = shutil.ignore_patterns(".venv*", ".git", "build", "solutions", "__pycache__", "*.egg-info",
                                    ".hypothesis", ".pytest_cache")
    shutil.copytree(ROOT, dest, ignore=ignore)
    return dest


@pytest.mark.once
def test_setup_from_a_path_with_spaces_from_another_directory_keeps_student_edits(tmp_path):
    """A fresh copy at a path with spaces, called from elsewhere: the venv is made, the package
    is installed from that copy; re-running setup (also after the pins change) leaves a
    student's notebook edit alone and does not reinstall when nothing changed."""
    repo = _copy_repository(tmp_path / "my courses" / "ik course")
    (repo / "environment.txt").write_text("# no pins: this test is about the entry point, not the pins\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "IKCOURSE_VENV"}
    entry = str(repo / "tools" / "course.py")
    proc = subprocess.run([sys.executable, entry, "setup"], capture_output=True, text=True, env=env, cwd=elsewhere,
                          timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    python = courselib.venv_python(repo / ".venv")
    where = subprocess.run([str(python), "-c", "import importlib.util as u; print(u.find_spec('ikcourse').origin)"],
                           capture_output=True, text=True, cwd=elsewhere)
    assert Path(where.stdout.strip()).parent == repo / "ikcourse", where

    notebook = repo / "notebooks" / "01_two_worlds.ipynb"
    nb = json.loads(notebook.read_text())
    nb["cells"][-1]["source"] = "My own notes: the elbow-up branch is the one I want.\n"
    notebook.write_text(json.dumps(nb, indent=1) + "\n")
    before = hashlib.sha256(notebook.read_bytes()).hexdigest()
    (repo / "environment.txt").write_text("# pins changed: setup installs again\n")
    proc = subprocess.run([sys.executable, entry, "setup"], capture_output=True, text=True, env=env, cwd=elsewhere,
                          timeout=900)
    assert proc.returncode == 0 and "installing" in proc.stderr, proc.stdout + proc.stderr
    assert hashlib.sha256(notebook.read_bytes()).hexdigest() == before
    proc = subprocess.run([sys.executable, entry, "setup"], capture_output=True, text=True, env=env, cwd=elsewhere,
                          timeout=120)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr     # nothing changed: nothing done
    assert hashlib.sha256(notebook.read_bytes()).hexdigest() == before


# ---------------------------------------------------------------------------- JupyterLab
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _lab_env(tmp_path: Path) -> dict:
    return {**os.environ, "JUPYTERLAB_SETTINGS_DIR": str(tmp_path / "settings"),
            "JUPYTERLAB_WORKSPACES_DIR": str(tmp_path / "workspaces"), "JUPYTER_CONFIG_DIR": str(tmp_path / "config"),
            "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime")}


def _start(args: list[str], env: dict, log: Path) -> subprocess.Popen:
    """``course.py ARGS`` in its own process group (stopped as one, by PID)."""
    return subprocess.Popen([sys.executable, str(COURSE), *args], env=env, cwd=ROOT, stdout=log.open("wb"),
                            stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def _serves(port: int, token: str, path: str, proc: subprocess.Popen, log: Path, within: float = 90) -> None:
    deadline = time.monotonic() + within
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/contents/{path}?content=0&token={token}",
                                        timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.25)
    pytest.fail(f"no JupyterLab answered on port {port} within {within} s: {log.read_text()[-2000:]}")


def _notebook_hashes() -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in (ROOT / "notebooks").glob("*.ipynb")}


@pytest.mark.once
@pytest.mark.skipif(os.name == "nt", reason="process groups by PID are POSIX here")
def test_lab_serves_notebook_01_a_second_lab_points_at_it_and_nothing_is_modified(tmp_path):
    env, port, token = _lab_env(tmp_path), _free_port(), secrets.token_hex(8)
    before = _notebook_hashes()
    log = tmp_path / "lab.log"
    proc = _start(["lab", "--no-browser", "--ip=127.0.0.1", f"--port={port}", "--port-retries=0",
                   f"--ServerApp.token={token}"], env, log)
    try:
        _serves(port, token, "01_two_worlds.ipynb", proc, log)
        again = course("lab", "--no-browser", env=env, timeout=120)
        assert again.returncode == 0, again.stderr
        assert "already running" in again.stderr and f":{port}/lab/tree/01_two_worlds.ipynb?token={token}" in again.stderr
        assert "Traceback" not in again.stderr
    finally:
        _stop(proc)
    assert _notebook_hashes() == before


@pytest.mark.once
@pytest.mark.skipif(os.name == "nt", reason="process groups by PID are POSIX here")
def test_present_serves_the_presentation_copies(tmp_path):
    env, port, token = _lab_env(tmp_path), _free_port(), secrets.token_hex(8)
    log = tmp_path / "present.log"
    proc = _start(["present", "--no-browser", "--ip=127.0.0.1", f"--port={port}", "--port-retries=0",
                   f"--ServerApp.token={token}"], env, log)
    try:
        _serves(port, token, "01_two_worlds.ipynb", proc, log)
    finally:
        _stop(proc)
    assert (ROOT / "build" / "live" / "01_two_worlds.ipynb").exists()


@pytest.mark.once
@pytest.mark.skipif(os.name == "nt", reason="process groups by PID are POSIX here")
def test_a_port_in_use_makes_jupyterlab_take_the_next_free_one(tmp_path):
    """JupyterLab's own behaviour, kept: it says the port is in use and serves on another."""
    env, token = _lab_env(tmp_path), secrets.token_hex(8)
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        log = tmp_path / "lab.log"
        proc = _start(["lab", "--no-browser", "--ip=127.0.0.1", f"--port={port}", f"--ServerApp.token={token}"],
                      env, log)
        try:
            deadline, servers = time.monotonic() + 90, []
            while time.monotonic() < deadline and not servers and proc.poll() is None:
                servers = [json.loads(p.read_text()) for p in (tmp_path / "runtime").glob("jpserver-*.json")]
                time.sleep(0.25)
            assert servers, log.read_text()[-2000:]
            other = servers[0]["port"]
            assert other != port
            _serves(other, token, "01_two_worlds.ipynb", proc, log)
            assert f"{port} is already in use" in log.read_text()
        finally:
            _stop(proc)


def test_courselib_doctests_and_second_python_choice():
    import doctest
    assert doctest.testmod(courselib).failed == 0
    found = courselib.second_python((3, 11))
    if found is not None:                     # here pyenv has 3.12 and 3.13: the newest is chosen
        exe, version = found
        assert version[:2] in courselib.SUPPORTED and version[:2] > (3, 11)
        others = [courselib.python_version(p) for p in courselib.candidate_pythons()]
        assert version == max(v for v in others if v and v[:2] in courselib.SUPPORTED)
    assert courselib.second_python(max(courselib.SUPPORTED)) is None
