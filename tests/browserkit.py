"""What the real-browser tests share (tests/test_browser.py, tests/test_hub.py, tests/test_repo2docker.py).

Debian's Chromium driven by Playwright (never Playwright's own browser), every non-loopback
request blocked; servers started in a process group of their own and stopped by their PID;
isolated JupyterLab settings; JupyterLab's app object driven from JavaScript (kernel idle,
run all); real slider drags; bounded waits. Nothing happens on import.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

CHROMIUM = Path(os.environ.get("IKCOURSE_CHROMIUM", "/usr/bin/chromium"))
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
OFFLINE = re.compile(r"^https?://(?!127\.0\.0\.1[:/])")
#: JupyterLab settings for a test: every cell in the DOM, no autosave, no news.
SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false",
                                                                         "checkForUpdates": False},
}
TEXT_REPR = re.compile(r"^\s*(HBox|VBox|Box|FloatSlider|IntSlider|Canvas|Output|FKExplorer|\w+Explorer)\(", re.M)

# Every promise awaited in the page is raced against a timer: a JupyterLab that never answers fails
# the test instead of hanging it (Playwright's evaluate has no timeout of its own).
_BOUNDED = """const bounded = (p, ms, what) => Promise.race([p, new Promise((_, no) =>
    setTimeout(() => no(new Error(what + ' did not finish within ' + ms / 1000 + ' s')), ms))]);"""
KERNEL_IDLE = """async () => {
  """ + _BOUNDED + """
  const app = window.jupyterapp; await bounded(app.restored, 30000, 'JupyterLab restore');
  const w = app.shell.currentWidget; await bounded(w.context.ready, 30000, 'the notebook');
  await bounded(w.sessionContext.ready, 30000, 'the kernel session');
  const k = w.sessionContext.session.kernel; await bounded(k.info, 30000, 'the kernel info');
  const t0 = Date.now();
  while (k.status !== 'idle') { if (Date.now() - t0 > 30000) throw new Error('kernel not idle: ' + k.status);
                                await new Promise(r => setTimeout(r, 100)); }
  return k.status;
}"""
RUN_ALL = """async () => {
  """ + _BOUNDED + """
  const app = window.jupyterapp;
  await bounded(app.commands.execute('notebook:run-all-cells'), 120000, 'run-all-cells');
  const k = app.shell.currentWidget.sessionContext.session.kernel; const t0 = Date.now();
  while (k.status !== 'idle') { if (Date.now() - t0 > 60000) throw new Error('run-all did not finish');
                                await new Promise(r => setTimeout(r, 100)); }
  return app.shell.currentWidget.content.widgets.length;
}"""


# ---------------------------------------------------------------------------- browser
def launch_chromium(playwright):
    """Debian's Chromium, headless; the test fails naming it when it is missing or does not start."""
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} not found: the browser tests need Debian's chromium (Linux only; "
                    "tools/course.py test installs it with apt-get, or: apt-get update && apt-get install -y chromium; "
                    "elsewhere set IKCOURSE_CHROMIUM to a Chromium executable)")
    try:
        return playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, timeout=30_000)
    except Exception as exc:
        pytest.fail(f"Chromium ({CHROMIUM}) did not start: {exc}")


def new_context(browser, **kw):
    """A 1280x720 browser context that aborts (and records) every request leaving 127.0.0.1."""
    ctx = browser.new_context(viewport={"width": 1280, "height": 720}, **kw)
    blocked: list[str] = []
    ctx.route(OFFLINE, lambda route: (blocked.append(route.request.url), route.abort()))
    ctx.set_default_timeout(20_000)
    return ctx, blocked


def write_lab_settings(settings_dir: Path) -> Path:
    """Write :data:`SETTINGS` into a JupyterLab user-settings folder; returns it."""
    for rel, value in SETTINGS.items():
        (settings_dir / rel).parent.mkdir(parents=True, exist_ok=True)
        (settings_dir / rel).write_text(json.dumps(value))
    return settings_dir


# ---------------------------------------------------------------------------- processes
def _own_group_and_die_with_parent() -> None:
    """In a server's child process: a process group of its own (stopped as one, by its PID),
    and SIGTERM when the test process dies, so a killed test run leaves no server behind."""
    os.setsid()
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def start_server(cmd: list[str], log: Path, **kw) -> subprocess.Popen:
    """Start ``cmd`` in a process group of its own, output to ``log``."""
    out = open(log, "w")
    try:
        if os.name == "nt":
            kw.setdefault("creationflags", subprocess.CREATE_NEW_PROCESS_GROUP)
        else:
            kw.setdefault("preexec_fn", _own_group_and_die_with_parent)
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, **kw)
    finally:
        out.close()                                   # the child holds its own copy
    proc.log = log
    return proc


def stop_server(proc: subprocess.Popen, timeout: float = 15) -> None:
    """Stop a server started by :func:`start_server` and its whole process group, by its PID."""
    if os.name == "nt":
        subprocess.run(["taskkill", "/T", "/F", "/PID", str(proc.pid)], capture_output=True, timeout=30)
        proc.wait(timeout=timeout)
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        pass
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)           # whatever is left of the group
    except ProcessLookupError:
        pass
    proc.wait(timeout=5)


def stop_pids(pids, timeout: float = 10) -> list[int]:
    """SIGTERM, then SIGKILL, each process in ``pids`` that still runs; returns the ones that did run."""
    import psutil                                     # a dependency of ipykernel, so in the course venv
    procs = []
    for pid in pids:
        try:
            procs.append(psutil.Process(pid))
        except psutil.NoSuchProcess:
            pass
    for p in procs:
        try:
            p.terminate()
        except psutil.NoSuchProcess:
            pass
    _, alive = psutil.wait_procs(procs, timeout=timeout)
    for p in alive:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass
    psutil.wait_procs(alive, timeout=5)
    return [p.pid for p in procs]


def log_tail(proc: subprocess.Popen, n: int = 3000) -> str:
    try:
        return Path(proc.log).read_text(errors="replace")[-n:]
    except OSError:
        return "(no log)"


def listening_addresses(pids) -> dict[int, set[str]]:
    """pid -> the IP addresses its TCP sockets listen on (processes that are gone are left out)."""
    import psutil
    out = {}
    for pid in pids:
        try:
            conns = psutil.Process(pid).net_connections(kind="inet")
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
        out[pid] = {c.laddr.ip for c in conns if c.status == psutil.CONN_LISTEN}
    return out


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_http(url: str, proc: subprocess.Popen, what: str, timeout: float = 60, ok=(200,)) -> float:
    """Poll ``url`` until it answers one of ``ok``; fail naming ``what`` if ``proc`` exits or time runs out.

    Returns the seconds waited."""
    t0 = time.monotonic()
    while True:
        if proc.poll() is not None:
            pytest.fail(f"{what} exited ({proc.returncode}):\n{log_tail(proc)}")
        try:
            with urllib.request.urlopen(url, timeout=2) as r:
                if r.status in ok:
                    return time.monotonic() - t0
        except urllib.error.HTTPError as exc:
            if exc.code in ok:
                return time.monotonic() - t0
        except OSError:
            pass
        if time.monotonic() - t0 > timeout:
            pytest.fail(f"{what} did not answer {url} within {timeout:.0f} s:\n{log_tail(proc)}")
        time.sleep(0.25)


def copy_working_tree(root: Path, dest: Path) -> Path:
    """Copy the files of the git working tree ``root`` (tracked and new, nothing git-ignored: no .venv,
    no build/) to ``dest``; returns ``dest``."""
    proc = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=root,
                          capture_output=True, text=True, timeout=60)
    if proc.returncode != 0:
        pytest.fail(f"git ls-files failed in {root}: {proc.stderr.strip()}")
    dest.mkdir(parents=True, exist_ok=True)
    for rel in filter(None, proc.stdout.split("\0")):
        src = root / rel
        if src.is_file():                             # a deleted, not yet committed file is listed too
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    return dest


# ---------------------------------------------------------------------------- JupyterLab pages
def canvas_image(locator) -> str:
    """The pixels of an ipympl figure (its first canvas) as a data URL."""
    return locator.locator("canvas").first.evaluate("c => c.toDataURL()")


def settled_image(locator, timeout: float = 10.0) -> str:
    """The figure's pixels once two reads 300 ms apart agree (the first draw may still be arriving)."""
    deadline, last = time.monotonic() + timeout, canvas_image(locator)
    while time.monotonic() < deadline:
        time.sleep(0.3)
        now = canvas_image(locator)
        if now == last:
            return now
        last = now
    pytest.fail(f"the ipympl figure kept changing for {timeout:.0f} s before any input")


def drag_slider(page, slider, dx: float):
    """A real mouse drag of a noUiSlider handle by ``dx`` pixels."""
    handle = slider.locator(".noUi-handle").first
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for i in range(1, 11):
        page.mouse.move(x + dx * i / 10, y)
        page.wait_for_timeout(20)
    page.mouse.up()


def wait_changed(read, before, what: str, timeout: float = 10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now = read()
        if now != before:
            return now
        time.sleep(0.1)
    pytest.fail(f"{what} did not change within {timeout:.0f} s (still {str(before)[:120]!r})")


def assert_widgets_rendered(page, where: str):
    text = page.locator(where).inner_text()
    assert "Error displaying widget" not in text, f"'Error displaying widget' in {where}"
    reprs = [t for t in page.locator(f"{where} .jp-OutputArea-output").all_inner_texts() if TEXT_REPR.search(t)]
    assert reprs == [], f"widgets shown as text reprs: {reprs[:3]}"


def wait_notebook_open(page, path: str, timeout: float = 60_000):
    """Wait until JupyterLab (``window.jupyterapp``) shows the notebook ``path`` with its kernel idle."""
    page.wait_for_function("() => window.jupyterapp && window.jupyterapp.shell.currentWidget "
                           "&& window.jupyterapp.shell.currentWidget.sessionContext "
                           f"&& window.jupyterapp.shell.currentWidget.context.path === {json.dumps(path)}",
                           timeout=timeout)
    page.evaluate(KERNEL_IDLE)
    assert page.locator(".jp-Dialog").count() == 0, page.locator(".jp-Dialog").inner_text()


def close_notebook(page):
    """Shut the page's kernel down (bounded) and close its browser context."""
    try:
        page.evaluate("() => Promise.race([window.jupyterapp.shell.currentWidget.sessionContext.shutdown(),"
                      " new Promise(r => setTimeout(r, 5000))])")
    finally:
        page.context.close()


def explorer_cell(page):
    """The first code cell of the open notebook that shows a slider (notebook 01: the FK explorer)."""
    cell = page.locator(".jp-Notebook .jp-CodeCell").filter(has=page.locator(".widget-slider")).first
    cell.wait_for(state="visible", timeout=20_000)
    return cell


def check_fk_explorer(page, shots: Path | None = None, prefix: str = "") -> dict:
    """Notebook 01 is open and run: the FK explorer renders (two sliders, an ipympl canvas, no text
    repr, no 'Error displaying widget') and a real drag of the θ2 slider changes its readout, the
    tip readout and the figure. Returns the readouts before and after."""
    assert_widgets_rendered(page, ".jp-Notebook")
    cell = explorer_cell(page)
    sliders = cell.locator(".widget-slider")
    assert sliders.count() == 2, "the FK explorer of a 2-link arm has two joint sliders"
    figure = cell.locator(".jupyter-matplotlib")
    figure.wait_for(state="visible", timeout=20_000)
    box = figure.locator("canvas").first.bounding_box()
    assert box and box["width"] > 300 and box["height"] > 200, f"ipympl canvas too small: {box}"
    readout = sliders.nth(1).locator(".widget-readout")
    html = cell.locator(".widget-html").last
    before = (readout.inner_text(), html.inner_text(), settled_image(figure))
    if shots:
        page.screenshot(path=shots / f"{prefix}01_before.png")
    drag_slider(page, sliders.nth(1), -60)
    after = (wait_changed(lambda: readout.inner_text(), before[0], "the θ2 slider readout"),
             wait_changed(lambda: html.inner_text(), before[1], "the tip readout"))
    wait_changed(lambda: canvas_image(figure), before[2], "the ipympl figure")
    if shots:
        page.screenshot(path=shots / f"{prefix}01_after_drag.png")
    return {"readout": (before[0], after[0]), "tip": (before[1], after[1])}
