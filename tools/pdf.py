"""PDFs of every course notebook: the deck, its speaker notes, and a student handout.

Usage (from the repository root, inside the course's venv)::

    python tools/pdf.py [--out build/pdf] [--no-notes] [--no-handout] [NOTEBOOK ...]

For every notebook (default: all of ``notebooks/``) this writes to ``<out>/`` (git-ignored):

* ``NN_name.slides.pdf``: the offline reveal.js deck of tools/slides.py printed by reveal's
  own print layout (``?print-pdf``), one 1280x720 px page (16:9) per slide **and per fragment
  state** (``pdfSeparateFragments``: a slide with k fragments gives k + 1 pages);
* ``NN_name.notes.pdf``: each slide once (all fragments shown), followed by a page with its
  speaker notes when it has any (reveal's ``showNotes: "separate-page"``);
* ``NN_name.handout.pdf``: the notebook as a document for students (nbconvert's HTML
  exporter, A4): text, equations, figures, code and outputs; explorers show their stored
  picture and controls (the saved widget state, rendered as in the decks). Left out: the
  navigation bar (``skip``), the speaker notes (they are in the notes PDF), and the code of
  cells tagged ``hide-input`` (as in the decks: the figure is what a reader needs).

Everything is printed by Debian's Chromium (``/usr/bin/chromium``, or ``IKCOURSE_CHROMIUM``)
through Playwright, offline: every non-loopback request is blocked, and printing waits until
reveal.js is ready, the saved widgets have rendered and MathJax has typeset every equation.
Before the print layout is made, each ipympl canvas is replaced by an image of itself (the
print layout copies a slide once per fragment state, and a copied canvas would be empty).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import sys
from pathlib import Path

import nbformat

sys.path.insert(0, str(Path(__file__).resolve().parent))
import buildlock  # noqa: E402
import nbtools  # noqa: E402
import slides  # noqa: E402

ROOT = nbtools.ROOT
DEFAULT_OUT = ROOT / "build" / "pdf"
CHROMIUM = Path(os.environ.get("IKCOURSE_CHROMIUM", "/usr/bin/chromium"))
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
OFFLINE = re.compile(r"^https?://(?!127\.0\.0\.1[:/])")
KINDS = ("slides", "notes", "handout")
HANDOUT_PAPER = "A4"

# ---------------------------------------------------------------------------- browser side
REVEAL = "Object.values(requirejs.s.contexts._.defined).find(m => m && m.slide && m.isReady)"
READY_JS = f"""() => {{
  if (!window.requirejs) return false;
  const R = {REVEAL};
  return !!(R && R.isReady());
}}"""
MATHJAX_IDLE_JS = """() => !window.MathJax || (MathJax.Hub && MathJax.Hub.queue && MathJax.Hub.queue.pending === 0
                     && !MathJax.Hub.queue.running && MathJax.isReady !== false
                     && document.querySelectorAll('.MathJax_Processing, .MathJax_Preview:not(:empty)').length === 0)"""
# every saved widget view rendered, every ipympl canvas drawn (not empty)
WIDGETS_JS = """() => {
  const views = document.querySelectorAll("script[type='application/vnd.jupyter.widget-view+json']").length;
  if (!views) return true;
  if (document.querySelectorAll('.jupyter-widgets').length === 0) return false;
  const figures = [...document.querySelectorAll('.jupyter-matplotlib')];
  return figures.every(f => { const c = f.querySelector('canvas'); if (!c || !c.width) return false;
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    for (let i = 3; i < d.length; i += 4 * 97) if (d[i]) return true; return false; });
}"""
# a canvas is copied empty: replace each by an image of what it shows, same size and place
FREEZE_CANVAS_JS = """() => {
  let n = 0;
  document.querySelectorAll('canvas').forEach(c => {
    const img = document.createElement('img');
    img.src = c.toDataURL('image/png');
    img.style.cssText = c.style.cssText;
    if (!img.style.width) img.style.width = c.width / (window.devicePixelRatio || 1) + 'px';
    if (!img.style.height) img.style.height = c.height / (window.devicePixelRatio || 1) + 'px';
    img.className = c.className; img.setAttribute('data-ikcourse', 'canvas');
    c.replaceWith(img); n++;
  });
  return n;
}"""
PRINT_LAYOUT_JS = f"""async (opts) => {{
  const R = {REVEAL};
  R.slide(0, 0);                       // every later slide is "future": its fragments hidden
  R.configure(Object.assign({{margin: 0, pdfMaxPagesPerSlide: 1}}, opts));
  // the screen layout centred slides with an inline `top`; print pages must start at 0
  document.querySelectorAll('.reveal .slides section').forEach(s => {{ s.style.top = ''; }});
  let deck = null;                     // the internal deck object (with its print controller)
  R.registerPlugin({{id: 'ikcourse-pdf-' + Date.now(), init: d => {{ deck = d; }}}});
  if (!deck || !deck.print) throw new Error('reveal.js print controller not reachable');
  history.replaceState(null, '', location.pathname + '?print-pdf');
  const ready = new Promise(r => R.addEventListener('pdf-ready', r));
  deck.print.setupPDF();
  await ready;
  // the screen's slide number sits at the bottom of the whole print layout: only the pages' own
  const style = document.createElement('style');
  style.textContent = 'html.print-pdf .reveal > .slide-number {{ display: none !important; }}';
  document.head.appendChild(style);
  // every page breaks after itself; after the last one that would add an empty page
  const pages = document.querySelectorAll('.pdf-page, .speaker-notes-pdf[data-layout="separate-page"]');
  pages[pages.length - 1].style.pageBreakAfter = 'auto';
  return document.querySelectorAll('.reveal .slides > .pdf-page, .reveal .slides > section > .pdf-page, '
                                    + '.speaker-notes-pdf[data-layout="separate-page"]').length;
}}"""
HANDOUT_CSS = """
<style type="text/css">
/* ikcourse handout: printed on paper, nothing scrolls sideways or is cut */
@page { size: PAPER; margin: 14mm 12mm 16mm 12mm; }
body { margin: 0 !important; padding: 0 !important; }
.jp-Notebook { padding: 0 !important; }
.jp-InputPrompt, .jp-OutputPrompt { display: none !important; }
:root { --jp-cell-prompt-width: 0px; --jp-code-font-size: 11.5px; }
pre, .jp-OutputArea-output pre, .highlight pre { white-space: pre-wrap !important; word-break: break-word; }
.jp-OutputArea-output, .jp-InputArea-editor { overflow: visible !important; }
img { max-width: 100% !important; height: auto; }
.widget-hbox, .jupyter-widgets.widget-hbox { flex-wrap: wrap; }
.jp-Cell, .jp-OutputArea-child, img, .jupyter-matplotlib, table { break-inside: avoid; }
h1, h2, h3 { break-after: avoid; }
</style>
""".replace("PAPER", HANDOUT_PAPER)


def _open(context, url: str, what: str):
    """A page at ``url`` with reveal (if any), the saved widgets and MathJax all done."""
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url, wait_until="load")
    if what == "deck":
        page.wait_for_function(READY_JS, timeout=30_000)
    page.wait_for_function(WIDGETS_JS, timeout=30_000, polling=200)
    page.wait_for_function(MATHJAX_IDLE_JS, timeout=60_000, polling=200)
    page.wait_for_timeout(200)
    page.wait_for_function(MATHJAX_IDLE_JS, timeout=60_000, polling=200)
    if errors:
        raise RuntimeError(f"{url}: JavaScript errors {errors[:3]}")
    return page


def print_deck(context, deck: Path, target: Path, notes: bool = False) -> int:
    """Print ``deck`` (a tools/slides.py deck) to ``target``; returns the pages laid out."""
    page = _open(context, deck.as_uri(), "deck")
    try:
        page.evaluate(FREEZE_CANVAS_JS)
        opts = ({"pdfSeparateFragments": False, "showNotes": "separate-page"} if notes
                else {"pdfSeparateFragments": True, "showNotes": False})
        pages = page.evaluate(PRINT_LAYOUT_JS, opts)
        page.wait_for_function(MATHJAX_IDLE_JS, timeout=60_000, polling=200)
        page.pdf(path=str(target), prefer_css_page_size=True, print_background=True)
    finally:
        page.close()
    return pages


def handout_notebook(nb):
    """The notebook as the handout shows it: no navigation (skip) or speaker-notes cells."""
    nb = nbformat.from_dict(nb)
    nb.cells = [c for c in nb.cells
                if c.metadata.get("slideshow", {}).get("slide_type") not in ("skip", "notes")]
    return nb


def handout_exporter():
    """nbconvert's HTML exporter (lab template) with the decks' local MathJax, require.js and widgets."""
    from nbconvert import HTMLExporter
    from traitlets.config import Config

    c = Config()
    c.HTMLExporter.mathjax_url = slides.URLS["mathjax_url"]
    c.HTMLExporter.require_js_url = slides.URLS["require_js_url"]
    c.HTMLExporter.widget_renderer_url = slides.URLS["widget_renderer_url"]
    c.HTMLExporter.jquery_url = slides.URLS["jquery_url"]
    c.TagRemovePreprocessor.enabled = True
    c.TagRemovePreprocessor.remove_input_tags = {slides.HIDE_INPUT_TAG}
    return HTMLExporter(config=c)


def write_handout_html(notebook: Path, folder: Path, exporter=None) -> Path:
    """``folder/NN_name.handout.html`` (offline; its assets under ``folder/vendor``)."""
    exporter = exporter or handout_exporter()
    body, _ = exporter.from_notebook_node(handout_notebook(nbformat.read(notebook, as_version=4)))
    body = body.replace("</head>", HANDOUT_CSS + "</head>", 1)
    # mermaid is imported from a CDN by the lab template; no notebook draws mermaid diagrams
    body = re.sub(r"<script type=\"module\">\s*import mermaid.*?</script>", "", body, flags=re.S)
    target = folder / f"{notebook.stem}.handout.html"
    target.write_text(body, encoding="utf-8")
    return target


def print_handout(context, html: Path, target: Path) -> None:
    page = _open(context, html.as_uri(), "handout")
    try:
        page.emulate_media(media="print")
        page.pdf(path=str(target), format=HANDOUT_PAPER, prefer_css_page_size=True, print_background=True,
                 display_header_footer=True, header_template="<span></span>",
                 footer_template=("<div style='font-size:8px;width:100%;text-align:center;color:#666'>"
                                  f"{html.name.split('.')[0]} · <span class='pageNumber'></span> / "
                                  "<span class='totalPages'></span></div>"))
    finally:
        page.close()


def pdf_paths(notebook: Path, out: Path = DEFAULT_OUT) -> dict[str, Path]:
    """Where the PDFs of ``notebook`` go: {"slides": ..., "notes": ..., "handout": ...}."""
    return {kind: out / f"{notebook.stem}.{kind}.pdf" for kind in KINDS}


def _stamp(notebook: Path, kind: str) -> str:
    """What a PDF is made from: the notebook, the deck exporter (tools/slides.py) and this file."""
    h = hashlib.sha256(slides._source_hash(notebook).encode() + kind.encode())
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()[:16]


def build(notebooks: list[Path] | None = None, out: Path = DEFAULT_OUT, kinds: tuple[str, ...] = KINDS,
          blocked: list[str] | None = None, force: bool = True) -> dict[Path, dict[str, Path]]:
    """Write the PDFs of ``notebooks`` (default: all) into ``out``; {notebook: {kind: pdf}}.

    Requests the browser tried to send off this machine are appended to ``blocked``. With
    ``force=False`` a PDF already printed from the same sources (a stamp in ``out/.stamps/``)
    is kept; the tests use this to print once.
    """
    from playwright import sync_api

    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"kinds: unknown {sorted(unknown)}, choose from {KINDS}")
    notebooks = notebooks or nbtools.notebook_paths()
    if not CHROMIUM.exists():
        raise RuntimeError(f"{CHROMIUM} not found: the PDFs are printed by Chromium (Debian: apt-get install "
                           "chromium; elsewhere set IKCOURSE_CHROMIUM to a Chromium)")
    out.mkdir(parents=True, exist_ok=True)
    decks = dict(zip(notebooks, slides.build(notebooks, force=False))) if {"slides", "notes"} & set(kinds) else {}
    html_dir = out / "html"
    if "handout" in kinds:
        html_dir.mkdir(parents=True, exist_ok=True)
        slides.unpack_assets(html_dir)
    blocked = [] if blocked is None else blocked
    exporter = None
    written: dict[Path, dict[str, Path]] = {}
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, timeout=60_000)
        try:
            context = browser.new_context(viewport={"width": slides.SLIDE_SIZE[0], "height": slides.SLIDE_SIZE[1]})
            context.route(OFFLINE, lambda route: (blocked.append(route.request.url), route.abort()))
            context.set_default_timeout(60_000)
            stamps = out / ".stamps"
            stamps.mkdir(exist_ok=True)
            for nb in notebooks:
                paths = pdf_paths(nb, out)
                written[nb] = {}
                for kind in (k for k in KINDS if k in kinds):
                    stamp, want = stamps / paths[kind].name, _stamp(nb, kind)
                    # another process (the tests' other worker) may be printing the same PDF: it waits
                    with buildlock.exclusive(stamps / f"{paths[kind].name}.lock"):
                        if not force and paths[kind].exists() and stamp.exists() and stamp.read_text() == want:
                            written[nb][kind] = paths[kind]
                            continue
                        stamp.unlink(missing_ok=True)
                        tmp = buildlock.temporary_beside(paths[kind])
                        if kind == "handout":
                            exporter = exporter or handout_exporter()
                            print_handout(context, write_handout_html(nb, html_dir, exporter), tmp)
                        else:
                            print_deck(context, decks[nb], tmp, notes=kind == "notes")
                        buildlock.replace_with(paths[kind], tmp)
                        stamp.write_text(want)
                    written[nb][kind] = paths[kind]
            context.close()
        finally:
            browser.close()
    return written


def page_count(pdf: Path) -> int:
    """Pages of a PDF this module wrote (counts its page objects; no PDF library needed)."""
    return len(re.findall(rb"/Type\s*/Page(?![s\w])", pdf.read_bytes()))


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--no-notes", action="store_true", help="skip the speaker-notes PDFs")
    parser.add_argument("--no-handout", action="store_true", help="skip the student handouts")
    parser.add_argument("notebooks", nargs="*", type=Path)
    args = parser.parse_args(argv)
    kinds = tuple(k for k in KINDS if not (k == "notes" and args.no_notes or k == "handout" and args.no_handout))
    blocked: list[str] = []
    try:
        written = build([p.resolve() for p in args.notebooks] or None, args.out.resolve(), kinds, blocked)
    except RuntimeError as exc:
        print(f"ikcourse: {exc}", file=sys.stderr)
        return 1
    for nb, pdfs in written.items():
        for kind, pdf in pdfs.items():
            rel = pdf.relative_to(ROOT) if pdf.is_relative_to(ROOT) else pdf
            print(f"wrote {rel}: {page_count(pdf)} pages, {pdf.stat().st_size / 1e6:.1f} MB")
    if blocked:
        print(f"ikcourse: the browser asked the network for {len(blocked)} files (blocked): {blocked[:3]}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
