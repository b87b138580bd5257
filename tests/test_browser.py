"""Real-browser test: Debian's Chromium (driven by Playwright) against a JupyterLab this test starts.

1. notebook 01 in JupyterLab: run all cells; the FK explorer's sliders and ipympl figure render
   (not "Error displaying widget", not a text repr) and a real drag of a slider changes the
   readout and the figure;
2. the click-to-target notebook (06): a real click on its ipympl canvas changes the figure
   (skipped, saying so, while that notebook does not exist);
3. the live slideshow (jupyterlab-slideshow) of notebook 01: a slide renders, and a slider on
   a slide renders and responds to a real mouse drag;
4. every static deck (tools/slides.py) at 1280x720, offline: no slide's content overflows.

JupyterLab serves a temporary COPY of the notebooks with isolated settings (autosave off,
no windowing, no news), on 127.0.0.1 with a token; every non-loopback request is blocked.
Screenshots go to build/screenshots/. Every wait is bounded; the server is stopped by PID.
`python3 tools/course.py test` installs Debian's chromium when it is missing.
"""

from __future__ import annotations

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
from playwright import sync_api as playwright_api   # pinned in environment.txt; its own browser is never used

import nbtools
import present
import slides

ROOT = nbtools.ROOT
pytestmark = pytest.mark.once      # starts servers and a browser: main pass only
CHROMIUM = Path(os.environ.get("IKCOURSE_CHROMIUM", "/usr/bin/chromium"))
SHOTS = ROOT / "build" / "screenshots"
NOTEBOOKS = nbtools.notebook_paths()
NB01 = "01_two_worlds.ipynb"
NB06 = "06_newton_raphson.ipynb"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
OFFLINE = re.compile(r"^https?://(?!127\.0\.0\.1[:/])")
SETTINGS = {
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {"fetchNews": "false",
                                                                         "checkForUpdates": False},
}
TEXT_REPR = re.compile(r"^\s*(HBox|VBox|Box|FloatSlider|IntSlider|Canvas|Output|FKExplorer|\w+Explorer)\(", re.M)



# ---------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} not found: the browser test needs Debian's chromium "
                    "(python3 tools/course.py test installs it on Linux with apt-get; or: apt-get update && apt-get install -y chromium; elsewhere set IKCOURSE_CHROMIUM)")
    with playwright_api.sync_playwright() as p:
        try:
            b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, timeout=30_000)
        except Exception as exc:
            pytest.fail(f"Chromium ({CHROMIUM}) did not start: {exc}")
        SHOTS.mkdir(parents=True, exist_ok=True)
        yield b
        b.close()


def _own_group_and_die_with_parent() -> None:
    """In the server's child process: a process group of its own (stopped as one, by its PID),
    and SIGTERM when the test process dies, so a killed test run leaves no server behind."""
    os.setsid()
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab on a temporary copy of the notebooks: (base url, token)."""
    tmp = tmp_path_factory.mktemp("lab")
    root = tmp / "notebooks"
    root.mkdir()
    for nb in NOTEBOOKS:
        shutil.copy(nb, root / nb.name)
    present.build([p for p in NOTEBOOKS if p.name == NB01], root / "live")   # what tools/course.py present serves
    settings = tmp / "settings"
    for rel, value in SETTINGS.items():
        (settings / rel).parent.mkdir(parents=True, exist_ok=True)
        (settings / rel).write_text(json.dumps(value))
    env = {**os.environ, "JUPYTERLAB_SETTINGS_DIR": str(settings),
           "JUPYTERLAB_WORKSPACES_DIR": str(tmp / "workspaces"), "JUPYTER_CONFIG_DIR": str(tmp / "config")}
    port, token = _free_port(), secrets.token_hex(16)
    log = (tmp / "lab.log").open("w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1", f"--port={port}",
         "--port-retries=0", f"--ServerApp.token={token}", f"--ServerApp.root_dir={root}",
         "--LabApp.expose_app_in_browser=True"],
        cwd=tmp, env=env, stdout=log, stderr=subprocess.STDOUT, preexec_fn=_own_group_and_die_with_parent)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            if proc.poll() is not None:
                pytest.fail(f"JupyterLab exited ({proc.returncode}):\n{(tmp / 'lab.log').read_text()[-3000:]}")
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"JupyterLab did not answer within 60 s:\n{(tmp / 'lab.log').read_text()[-3000:]}")
            time.sleep(0.25)
        yield base, token
    finally:
        os.killpg(proc.pid, signal.SIGTERM)          # the server and its kernels, by the server's PID
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=5)
        log.close()


def _context(browser, **kw):
    ctx = browser.new_context(viewport={"width": 1280, "height": 720}, **kw)
    blocked: list[str] = []
    ctx.route(OFFLINE, lambda route: (blocked.append(route.request.url), route.abort()))
    ctx.set_default_timeout(20_000)
    return ctx, blocked


KERNEL_IDLE = """async () => {
  const app = window.jupyterapp; await app.restored;
  const w = app.shell.currentWidget; await w.context.ready; await w.sessionContext.ready;
  const k = w.sessionContext.session.kernel; await k.info;
  const t0 = Date.now();
  while (k.status !== 'idle') { if (Date.now() - t0 > 30000) throw new Error('kernel not idle: ' + k.status);
                                await new Promise(r => setTimeout(r, 100)); }
  return k.status;
}"""
RUN_ALL = """async () => {
  const app = window.jupyterapp;
  await app.commands.execute('notebook:run-all-cells');
  const k = app.shell.currentWidget.sessionContext.session.kernel; const t0 = Date.now();
  while (k.status !== 'idle') { if (Date.now() - t0 > 60000) throw new Error('run-all did not finish');
                                await new Promise(r => setTimeout(r, 100)); }
  return app.shell.currentWidget.content.widgets.length;
}"""


def open_notebook(browser, lab, name):
    """A page with ``name`` open in JupyterLab, every cell run, the kernel idle."""
    base, token = lab
    ctx, blocked = _context(browser)
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    # a workspace of its own, so this page does not restore notebooks another page opened
    workspace = re.sub(r"\W", "-", name) + "-" + secrets.token_hex(4)
    page.goto(f"{base}/lab/workspaces/{workspace}/tree/{name}?token={token}", wait_until="domcontentloaded")
    page.wait_for_function("() => window.jupyterapp && window.jupyterapp.shell.currentWidget "
                           "&& window.jupyterapp.shell.currentWidget.sessionContext "
                           f"&& window.jupyterapp.shell.currentWidget.context.path === {json.dumps(name)}",
                           timeout=30_000)
    page.evaluate(KERNEL_IDLE)
    assert page.locator(".jp-Dialog").count() == 0, page.locator(".jp-Dialog").inner_text()
    page.evaluate(RUN_ALL)
    return page, blocked, errors


def close_notebook(page):
    """Shut the page's kernel down (bounded) and close its browser context."""
    try:
        page.evaluate("() => Promise.race([window.jupyterapp.shell.currentWidget.sessionContext.shutdown(),"
                      " new Promise(r => setTimeout(r, 5000))])")
    finally:
        page.context.close()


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


# ---------------------------------------------------------------------------- 1 and 3: notebook 01
@pytest.fixture
def nb01(browser, lab):
    if not any(p.name == NB01 for p in NOTEBOOKS):
        pytest.fail(f"notebooks/{NB01} is missing")
    page, blocked, errors = open_notebook(browser, lab, NB01)
    yield page
    close_notebook(page)
    assert blocked == [], f"requests to the outside world: {blocked[:5]}"


def explorer_cell(page):
    cell = page.locator(".jp-Notebook .jp-CodeCell").filter(has=page.locator(".widget-slider")).first
    cell.wait_for(state="visible", timeout=20_000)
    return cell


def test_notebook01_widgets_render_and_respond_in_jupyterlab(nb01):
    page = nb01
    assert_widgets_rendered(page, ".jp-Notebook")
    assert page.locator(".jp-Notebook .jp-OutputArea-output img[src^='data:image/png']").count() >= 3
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
    assert before[0] == "70" and "(1.190, 2.225)" in before[1], before[:2]
    page.screenshot(path=SHOTS / "lab_01_before.png")
    drag_slider(page, sliders.nth(1), -60)
    wait_changed(lambda: readout.inner_text(), before[0], "the θ2 slider readout")
    wait_changed(lambda: html.inner_text(), before[1], "the tip readout")
    wait_changed(lambda: canvas_image(figure), before[2], "the ipympl figure")
    page.screenshot(path=SHOTS / "lab_01_after_drag.png")


def test_live_slideshow_renders_a_slide_and_a_working_slider(browser, lab):
    """The presentation copy (tools/present.py) of notebook 01 in jupyterlab-slideshow."""
    page, blocked, errors = open_notebook(browser, lab, f"live/{NB01}")
    try:
        _present(page)
    finally:
        close_notebook(page)
    assert blocked == [], f"requests to the outside world: {blocked[:5]}"


def _present(page):
    page.evaluate("() => { window.jupyterapp.shell.currentWidget.content.activeCellIndex = 0; }")
    page.evaluate("() => window.jupyterapp.commands.execute('deck:start')")
    page.wait_for_selector("body[data-jp-deck-mode='presenting']", state="attached", timeout=15_000)
    onscreen = page.locator(".jp-Cell.jp-deck-mod-onscreen")
    onscreen.first.wait_for(state="visible", timeout=10_000)
    assert "01 · A robot arm lives in two worlds" in onscreen.first.inner_text()
    page.screenshot(path=SHOTS / "deck_live_01_title.png")
    # one step with the on-screen remote (a real click), then out, and in again at the explorer's cell
    page.locator(".jp-Deck-Remote button.jp-deck-mod-direction-forward").click()
    page.wait_for_function("() => !document.querySelector('.jp-Cell.jp-deck-mod-onscreen')"
                           ".innerText.includes('01 · A robot arm')", timeout=10_000)
    page.evaluate("() => window.jupyterapp.commands.execute('deck:stop')")
    page.wait_for_function("() => document.body.dataset.jpDeckMode !== 'presenting'", timeout=10_000)
    page.locator(".jp-Notebook .widget-slider").first.wait_for(state="attached", timeout=20_000)
    index = page.evaluate("() => window.jupyterapp.shell.currentWidget.content.widgets"
                          ".findIndex(c => c.node.querySelector('.widget-slider'))")
    assert index > 0, "no cell of notebook 01 shows a slider"
    page.evaluate(f"() => {{ window.jupyterapp.shell.currentWidget.content.activeCellIndex = {index}; }}")
    page.evaluate("() => window.jupyterapp.commands.execute('deck:start')")
    page.wait_for_selector("body[data-jp-deck-mode='presenting']", state="attached", timeout=15_000)
    slide = page.locator(".jp-Cell.jp-deck-mod-onscreen").filter(has=page.locator(".widget-slider")).first
    slide.wait_for(state="visible", timeout=10_000)
    assert_widgets_rendered(page, ".jp-Notebook")
    slider = slide.locator(".widget-slider").first
    figure = slide.locator(".jupyter-matplotlib")
    readout = slider.locator(".widget-readout")
    before = (readout.inner_text(), settled_image(figure))
    page.screenshot(path=SHOTS / "deck_live_01_explorer.png")
    drag_slider(page, slider, 40)
    wait_changed(lambda: readout.inner_text(), before[0], "the slider readout on the slide")
    wait_changed(lambda: canvas_image(figure), before[1], "the ipympl figure on the slide")
    page.screenshot(path=SHOTS / "deck_live_01_after_drag.png")
    page.evaluate("() => window.jupyterapp.commands.execute('deck:stop')")


# ---------------------------------------------------------------------------- 2: click-to-target
def test_click_to_target_canvas_responds_to_a_real_click(browser, lab):
    if not any(p.name == NB06 for p in NOTEBOOKS):
        pytest.skip(f"notebooks/{NB06} does not exist yet: the click-to-target part runs once it is merged")
    page, blocked, errors = open_notebook(browser, lab, NB06)
    try:
        assert_widgets_rendered(page, ".jp-Notebook")
        figures = page.locator(".jp-Notebook .jupyter-matplotlib")
        assert figures.count() >= 1, "no ipympl figure rendered in notebook 06"
        changed = []
        for i in range(figures.count()):
            fig = figures.nth(i)
            fig.scroll_into_view_if_needed()
            canvas = fig.locator("canvas").last
            box = canvas.bounding_box()
            before = settled_image(fig)
            page.mouse.click(box["x"] + box["width"] * 0.62, box["y"] + box["height"] * 0.38)
            deadline = time.monotonic() + 8
            while time.monotonic() < deadline and canvas_image(fig) == before:
                time.sleep(0.1)
            if canvas_image(fig) != before:
                changed.append(i)
                settled_image(fig)
                page.screenshot(path=SHOTS / "lab_06_after_click.png")
                break
        assert changed, "a real click on notebook 06's ipympl canvases changed none of them"
        assert blocked == [], f"requests to the outside world: {blocked[:5]}"
    finally:
        close_notebook(page)


# ---------------------------------------------------------------------------- 4: static decks
OVERFLOW_JS = """() => {
  const R = Object.values(requirejs.s.contexts._.defined).find(m => m && m.slide);
  R.configure({transition: 'none'});
  const size = R.getComputedSlideSize(), out = [];
  R.getHorizontalSlides().forEach((h, i) => {
    const n = h.querySelectorAll(':scope > section').length || 1;
    for (let v = 0; v < n; v++) {
      R.slide(i, v);
      const s = R.getCurrentSlide();
      let bottom = 0, right = 0;
      s.querySelectorAll('*').forEach(e => { const r = e.getBoundingClientRect();
        if (r.height > 0 && r.width > 0) { bottom = Math.max(bottom, r.bottom); right = Math.max(right, r.right); } });
      const wide = [...s.querySelectorAll('pre, .jp-OutputArea-output, .jp-InputArea, table')]
        .filter(e => e.scrollWidth > e.clientWidth + 1).length;
      const title = ((s.querySelector('h1, h2, h3') || {}).textContent || s.textContent.trim().slice(0, 40)).replace('¶', '');
      out.push({h: i, v, title, height: s.scrollHeight, limit: size.height, bottom: Math.round(bottom),
                right: Math.round(right), wide});
    }
  });
  return out;
}"""


def deck_overflows(page) -> list[str]:
    bad = []
    for s in page.evaluate(OVERFLOW_JS):
        why = []
        if s["height"] > s["limit"] + 1 or s["bottom"] > 720 + 1:
            why.append(f"{s['height']} px tall (bottom at {s['bottom']}) > 720")
        if s["right"] > 1280 + 1 or s["wide"]:
            why.append(f"too wide ({s['wide']} blocks scroll sideways, right edge at {s['right']})")
        if why:
            bad.append(f"slide {s['h']}.{s['v']} {s['title']!r}: " + "; ".join(why))
    return bad


def test_static_decks_fit_1280x720_offline(browser):
    decks = slides.build(NOTEBOOKS, force=False)
    ctx, blocked = _context(browser)
    problems = {}
    try:
        for deck in decks:
            page = ctx.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(deck.as_uri(), wait_until="load")
            page.wait_for_function("() => window.requirejs && Object.values(requirejs.s.contexts._.defined)"
                                   ".some(m => m && m.slide && m.isReady && m.isReady())", timeout=20_000)
            page.wait_for_function("() => window.MathJax && MathJax.Hub && MathJax.Hub.queue.pending === 0 "
                                   "&& !MathJax.Hub.queue.running", timeout=20_000)
            if page.locator("script[type='application/vnd.jupyter.widget-view+json']").count():
                page.wait_for_selector(".widget-slider", state="attached", timeout=20_000)
                assert page.locator("text=Error displaying widget").count() == 0, deck.name
            page.wait_for_timeout(300)
            bad = deck_overflows(page)
            if bad:
                problems[deck.name] = bad
            page.evaluate("() => Object.values(requirejs.s.contexts._.defined).find(m => m && m.slide).slide(0, 0)")
            page.screenshot(path=SHOTS / f"static_{deck.stem}.png")
            assert errors == [], f"{deck.name}: JavaScript errors {errors[:3]}"
            if deck == decks[0]:
                # the check can fail: a too-tall block and a too-long code line on the first slide
                page.evaluate("""() => { const s = Object.values(requirejs.s.contexts._.defined)
                    .find(m => m && m.slide).getSlide(0, 0);
                    const d = document.createElement('div'); d.style.height = '900px'; s.prepend(d);
                    const p = document.createElement('pre'); p.style.overflowX = 'auto';
                    p.textContent = 'x = 1  # ' + 'long '.repeat(80); s.append(p); }""")
                planted = deck_overflows(page)
                assert planted and planted[0].startswith("slide 0.0") and "> 720" in planted[0] \
                    and "too wide" in planted[0], planted
            page.close()
    finally:
        ctx.close()
    assert blocked == [], f"a static deck asked the network for {blocked[:5]}"
    assert problems == {}, "slides overflow 1280x720:\n" + "\n".join(
        f"{name}: {line}" for name, lines in problems.items() for line in lines)
