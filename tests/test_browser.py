"""Real-browser test: Debian's Chromium (driven by Playwright) against a JupyterLab this test starts.

1. notebook 01 in JupyterLab: run all cells; the FK explorer's sliders and ipympl figure render
   (not "Error displaying widget", not a text repr) and a real drag of a slider changes the
   readout and the figure;
2. the click-to-target notebook (06): a real click on its ipympl canvas changes the figure
   (skipped, saying so, while that notebook does not exist); the same for notebook 10's solver
   gallery (a click sets the target of every solver) and its secondary-gain slider;
3. the live slideshow (jupyterlab-slideshow) of notebook 01: a slide renders, and a slider on
   a slide renders and responds to a real mouse drag;
4. every static deck (tools/slides.py) at 1280x720, offline: no slide's content overflows.

JupyterLab serves a temporary COPY of the notebooks with isolated settings (autosave off,
no windowing, no news), on 127.0.0.1 with a token; every non-loopback request is blocked.
Screenshots go to build/screenshots/. Every wait is bounded; the server is stopped by PID.
`python3 tools/course.py test` installs Debian's chromium when it is missing.
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
import sys
import time

import pytest
from playwright import sync_api as playwright_api   # pinned in environment.txt; its own browser is never used

import nbtools
import present
import slides
from browserkit import (RUN_ALL, assert_widgets_rendered, canvas_image, check_fk_explorer, close_notebook,
                        drag_slider, free_port, launch_chromium, new_context, settled_image,
                        start_server, stop_server, wait_changed, wait_http, wait_notebook_open,
                        write_lab_settings)

ROOT = nbtools.ROOT
pytestmark = pytest.mark.once      # starts servers and a browser: main pass only
SHOTS = ROOT / "build" / "screenshots"
NOTEBOOKS = nbtools.notebook_paths()
NB01 = "01_two_worlds.ipynb"
NB06 = "06_newton_raphson.ipynb"
NB10 = "10_ik_in_practice.ipynb"


# ---------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def browser():
    with playwright_api.sync_playwright() as p:
        b = launch_chromium(p)
        SHOTS.mkdir(parents=True, exist_ok=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab on a temporary copy of the notebooks: (base url, token)."""
    tmp = tmp_path_factory.mktemp("lab")
    root = tmp / "notebooks"
    root.mkdir()
    for nb in NOTEBOOKS:
        shutil.copy(nb, root / nb.name)
    present.build([p for p in NOTEBOOKS if p.name == NB01], root / "live")   # what tools/course.py present serves
    settings = write_lab_settings(tmp / "settings")
    env = {**os.environ, "JUPYTERLAB_SETTINGS_DIR": str(settings),
           "JUPYTERLAB_WORKSPACES_DIR": str(tmp / "workspaces"), "JUPYTER_CONFIG_DIR": str(tmp / "config")}
    port, token = free_port(), secrets.token_hex(16)
    proc = start_server(
        [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip=127.0.0.1", f"--port={port}",
         "--port-retries=0", f"--ServerApp.token={token}", f"--ServerApp.root_dir={root}",
         "--LabApp.expose_app_in_browser=True"],
        tmp / "lab.log", cwd=tmp, env=env)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_http(f"{base}/api/status?token={token}", proc, "JupyterLab", timeout=60)
        yield base, token
    finally:
        stop_server(proc)                 # the server and its kernels, by the server's PID


def _context(browser, **kw):
    return new_context(browser, **kw)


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
    wait_notebook_open(page, name, timeout=30_000)
    page.evaluate(RUN_ALL)
    return page, blocked, errors


# ---------------------------------------------------------------------------- 1 and 3: notebook 01
@pytest.fixture
def nb01(browser, lab):
    if not any(p.name == NB01 for p in NOTEBOOKS):
        pytest.fail(f"notebooks/{NB01} is missing")
    page, blocked, errors = open_notebook(browser, lab, NB01)
    yield page
    close_notebook(page)
    assert blocked == [], f"requests to the outside world: {blocked[:5]}"


def test_notebook01_widgets_render_and_respond_in_jupyterlab(nb01):
    page = nb01
    assert page.locator(".jp-Notebook .jp-OutputArea-output img[src^='data:image/png']").count() >= 3
    seen = check_fk_explorer(page, SHOTS, prefix="lab_")
    assert seen["readout"][0] == "70" and "(1.190, 2.225)" in seen["tip"][0], seen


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


def test_practice_explorers_respond_to_a_real_click_and_drag(browser, lab):
    """Notebook 10: a click in the solver gallery re-solves every panel; the k0 slider re-runs the path."""
    if not any(p.name == NB10 for p in NOTEBOOKS):
        pytest.skip(f"notebooks/{NB10} does not exist yet")
    page, blocked, errors = open_notebook(browser, lab, NB10)
    try:
        assert_widgets_rendered(page, ".jp-Notebook")
        figures = page.locator(".jp-Notebook .jupyter-matplotlib")
        assert figures.count() >= 3, "notebook 10 should show three ipympl explorers"
        gallery = figures.last                     # the solver gallery is the last explorer
        gallery.scroll_into_view_if_needed()
        canvas = gallery.locator("canvas").last
        box = canvas.bounding_box()
        before = settled_image(gallery)
        page.mouse.click(box["x"] + box["width"] * 0.10, box["y"] + box["height"] * 0.30)
        wait_changed(lambda: canvas_image(gallery), before, "the solver gallery after a click")
        page.screenshot(path=SHOTS / "lab_10_gallery_after_click.png")
        slider = page.locator(".jp-Notebook .widget-slider", has_text="k₀").first
        secondary = page.locator(".jp-Notebook .jp-OutputArea-output",
                                 has=page.locator(".widget-slider", has_text="k₀")).locator(".jupyter-matplotlib").first
        secondary.scroll_into_view_if_needed()
        before = settled_image(secondary)
        drag_slider(page, slider, 60)
        wait_changed(lambda: canvas_image(secondary), before, "the secondary-gain explorer after a drag")
        page.screenshot(path=SHOTS / "lab_10_secondary_after_drag.png")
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
