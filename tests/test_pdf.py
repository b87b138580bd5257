"""PDFs (tools/pdf.py): every notebook's deck, speaker notes and handout, opened with pypdfium2.

The PDFs are built once per test session, a notebook's three at a time (into the git-ignored
build/pdf/, by Debian's Chromium, offline). Every PDF is checked for its page count and page size and for blank
pages (each page rendered); every page's text for raw TeX (``$...$``, ``\\frac``: an
equation MathJax did not typeset) and widget placeholders. The checks themselves are shown
to fail on a blank page and on a page of untypeset TeX.
"""

from __future__ import annotations

import re

import nbformat
import pytest

try:
    import pypdfium2 as pdfium      # tools/test-requirements.txt
except ImportError:                 # the second-Python pass installs no test tools and runs no `once` test
    pdfium = None

import nbtools
import pdf

pytestmark = pytest.mark.once      # starts a browser and prints ~30 PDFs: main pass only
NOTEBOOKS = nbtools.notebook_paths()
SLIDE_PT = (960.0, 540.0)          # 1280 x 720 CSS px at 96 px/in = 72 pt/in
A4_PT = (595.0, 842.0)
#: TeX a reader should never see: a $...$ with a command or sub/superscript, display $$, \( \[,
#: or a bare TeX command of the kind the notebooks use
RAW_TEX = re.compile(r"\$[^$\n]{0,80}?[\\^_{][^$\n]{0,80}?\$|\$\$|\\[(\[]|\\(frac|theta|alpha|beta|gamma|lambda|sigma|"
                     r"phi|sqrt|dot|left|right|mathbf|mathrm|begin|end|cdot|partial|sum|lVert|rVert|quad|text|tan"
                     r"|cos|sin|approx|le|ge|times|top|dagger)(?![A-Za-z])")
SLIDE_NUMBER = re.compile(r"(\d+)\s*/\s*\d+\s*$")      # "c / t" in a slide page's corner, printed last
PLACEHOLDERS = ("Error displaying widget", "Loading widgets", "HBox(children=", "VBox(children=", "Canvas(toolbar=")


def slide_counts(path) -> tuple[int, int, int]:
    """(leaf slides, fragments, leaf slides with speaker notes) from the slideshow metadata."""
    nb = nbformat.read(path, as_version=4)
    leaves = fragments = 0
    with_notes: set[int] = set()
    for cell in nb.cells:
        kind = cell.metadata.get("slideshow", {}).get("slide_type", "-")
        if kind in ("slide", "subslide") or (leaves == 0 and kind not in ("skip", "notes")):
            leaves += 1
        if kind == "fragment":
            fragments += 1
        if kind == "notes":
            with_notes.add(max(leaves, 1))
    return leaves, fragments, len(with_notes)


def code_text(path) -> str:
    """Code sources and text outputs of a notebook: where TeX may legitimately appear verbatim."""
    nb = nbformat.read(path, as_version=4)
    parts = []
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        parts.append(cell.source)
        for out in cell.get("outputs", []):
            parts.append(out.get("text", "") + out.get("data", {}).get("text/plain", ""))
    return re.sub(r"\s+", "", "\n".join(parts))


def first_words(path, n: int = 6) -> str | None:
    """The first ``n`` words of the notebook's first speaker-notes cell, as printed (None: no notes)."""
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.metadata.get("slideshow", {}).get("slide_type") == "notes":
            words = re.sub(r"[*_`]", "", cell.source).split()
            if "$" not in " ".join(words[:n]):
                return " ".join(words[:n])
    return None


def page_texts(document) -> list[str]:
    return [document[i].get_textpage().get_text_range() for i in range(len(document))]


def ink(page, footer: float = 0.07) -> float:
    """Fraction of non-white pixels of a page rendered small, leaving out the footer strip
    (the slide number / page number, which alone does not make a page worth printing)."""
    image = page.render(scale=0.25, grayscale=True).to_pil().convert("L")
    w, h = image.size
    histogram = image.crop((0, 0, w, int(h * (1 - footer)))).histogram()
    return sum(histogram[:235]) / sum(histogram)


def raw_tex(text: str, allowed: str = "") -> list[str]:
    """TeX fragments in a page's text that are not verbatim code (``allowed``, whitespace removed).

    A fragment counts as code only together with its neighbours on the printed line (up to
    12 characters each side), so a ``\\frac`` in some code cell does not excuse one elsewhere.
    """
    hits = []
    for m in RAW_TEX.finditer(text):
        start = max(text.rfind("\n", 0, m.start()) + 1, m.start() - 12)
        end = text.find("\n", m.end())
        end = min(len(text) if end < 0 else end, m.end() + 12)
        if re.sub(r"\s+", "", text[start:end]) not in allowed:
            hits.append(text[start:end].strip())
    return hits


def _need_pdfium() -> None:
    if pdfium is None:
        pytest.fail("pypdfium2 is not installed: it is pinned in tools/test-requirements.txt, which "
                    "python3 tools/course.py test installs")


_BUILT: dict = {}      # this process's PDFs, {notebook: {kind: path}}


@pytest.fixture
def built(path):
    """The three PDFs of ``path``, printed once per run (conftest keeps a notebook's PDF tests on one
    worker; PDFs of unchanged sources are reused across runs, and the other worker never prints the
    same PDF at the same time: tools/buildlock.py)."""
    _need_pdfium()
    if path not in _BUILT:
        blocked: list[str] = []
        _BUILT.update(pdf.build([path], blocked=blocked, force=False))
        assert blocked == [], f"printing asked the network for {blocked[:5]}"
    return _BUILT


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_deck_and_notes_pdfs_have_a_page_per_slide_and_fragment_state(path, built):
    leaves, fragments, noted = slide_counts(path)
    slides_pdf = pdfium.PdfDocument(built[path]["slides"])
    notes_pdf = pdfium.PdfDocument(built[path]["notes"])
    assert len(slides_pdf) == leaves + fragments, (len(slides_pdf), leaves, fragments)
    assert len(notes_pdf) == leaves + noted, (len(notes_pdf), leaves, noted)
    for document in (slides_pdf, notes_pdf):
        for i in range(len(document)):
            w, h = document[i].get_size()
            assert abs(w - SLIDE_PT[0]) < 1 and abs(h - SLIDE_PT[1]) < 1, (i, w, h)   # 16:9, 1280x720 px
    texts = page_texts(slides_pdf)
    # each page shows its slide number: page k+1 belongs to the slide numbered in its footer
    numbers = [int(m.group(1)) for t in texts for m in [SLIDE_NUMBER.search(t)] if m]
    assert len(numbers) == len(texts) and numbers == sorted(numbers) and numbers[-1] == leaves
    assert len(set(numbers)) == leaves                    # fragment states repeat their slide's number
    # the notes pages are the ones without a slide number, and they hold the notes' text
    notes_pages = [t for t in page_texts(notes_pdf) if not SLIDE_NUMBER.search(t)]
    assert len(notes_pages) == noted and all(len(t.strip()) > 20 for t in notes_pages)
    first = first_words(path)
    assert first is None or first in re.sub(r"\s+", " ", " ".join(notes_pages)), first


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_pdf_page_is_blank_and_every_equation_is_typeset(path, built):
    allowed = code_text(path)
    for kind, file in built[path].items():
        document = pdfium.PdfDocument(file)
        assert len(document) >= 1, file.name
        blank = [i + 1 for i in range(len(document)) if ink(document[i]) < 0.002]
        assert blank == [], f"{file.name}: blank pages {blank}"
        for i, text in enumerate(page_texts(document)):
            assert raw_tex(text, allowed) == [], f"{file.name} page {i + 1}: untypeset TeX {raw_tex(text, allowed)[:5]}"
            assert not [p for p in PLACEHOLDERS if p in text], f"{file.name} page {i + 1}: a widget placeholder"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_handout_is_a4_with_the_figures_and_explorer_pictures(path, built):
    nb = nbformat.read(path, as_version=4)
    document = pdfium.PdfDocument(built[path]["handout"])
    for i in range(len(document)):
        w, h = document[i].get_size()
        assert abs(w - A4_PT[0]) < 2 and abs(h - A4_PT[1]) < 2, (i, w, h)
    pngs = sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    state = nb.metadata.get("widgets", {}).get("application/vnd.jupyter.widget-state+json", {}).get("state", {})
    canvases = sum(m["model_name"] == "MPLCanvasModel" for m in state.values())
    images = sum(len(list(document[i].get_objects(filter=[pdfium.raw.FPDF_PAGEOBJ_IMAGE], max_depth=15)))
                 for i in range(len(document)))
    assert images >= pngs + canvases, (images, pngs, canvases)
    text = re.sub(r"\s+", " ", "\n".join(page_texts(document)))
    title = nb.cells[0].source.splitlines()[0].lstrip("# ").strip()
    assert title[:20] in text                                       # text is text, not a picture
    first = first_words(path)
    assert first is None or first not in text                      # notes are in the notes PDF only


def test_the_checks_can_fail(tmp_path):
    _need_pdfium()
    blank = pdfium.PdfDocument.new()
    blank.new_page(*SLIDE_PT)
    assert ink(blank[0]) < 0.002
    # a page of TeX that MathJax never saw: Chromium prints it as plain text
    from playwright import sync_api
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(pdf.CHROMIUM), args=pdf.ARGS)
        page = browser.new_page()
        page.set_content(r"<p>the law of cosines $\cos\alpha = \frac{a^2}{2}$ and $x_e$</p>")
        page.pdf(path=str(tmp_path / "raw.pdf"))
        browser.close()
    text = page_texts(pdfium.PdfDocument(tmp_path / "raw.pdf"))[0]
    assert len(raw_tex(text)) >= 2 and ink(pdfium.PdfDocument(tmp_path / "raw.pdf")[0], 0) > 0
    assert raw_tex("label = r'$x_e$'", allowed="label=r'$x_e$'") == []   # verbatim code is allowed
    assert raw_tex("the tip $x_e$ moves", allowed="label=r'$x_e$'") != []   # ... only as that code
