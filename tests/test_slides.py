"""Static slide decks: every notebook exports to a reveal.js deck that needs no network.

The decks are built once (``tools/slides.py``, into the git-ignored ``build/slides/``; a deck
already built from the same notebook is reused) and checked here without a browser; the
browser test (tests/test_browser.py) opens them at 1280x720 and checks that nothing overflows.
"""

import re

import nbformat
import pytest

import nbtools
import present
import slides

NOTEBOOKS = nbtools.notebook_paths()


@pytest.fixture(scope="module")
def decks():
    return dict(zip(NOTEBOOKS, slides.build(NOTEBOOKS, force=False)))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_deck_needs_no_network(path, decks):
    deck = decks[path]
    html = deck.read_text(encoding="utf-8")
    refs = slides.deck_references(html)
    # what nbconvert would otherwise fetch from CDNs is referenced, locally
    for needed in ("reveal.js", "require.js", "jquery", "MathJax.js", "reveal.css"):
        assert any(needed in r for r in refs), (needed, refs)
    if "widgets" in nbformat.read(path, as_version=4).metadata:
        assert any("embed-amd.js" in r for r in refs)
        assert (deck.parent / "jupyter-matplotlib.js").exists()
    assert slides.offline_problems(deck) == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_deck_follows_the_slideshow_metadata(path, decks):
    nb = nbformat.read(path, as_version=4)
    html = decks[path].read_text(encoding="utf-8")
    kinds = [c.metadata.get("slideshow", {}).get("slide_type", "-") for c in nb.cells]
    slides_and_subslides = sum(k in ("slide", "subslide") for k in kinds)
    # every slide/subslide is a <section> of its own (reveal nests subslides in a section per slide)
    leaf_sections = len(re.findall(r"<section\b", html)) - kinds.count("slide")
    assert leaf_sections == slides_and_subslides
    assert html.count('<aside class="notes">') == kinds.count("notes")
    assert f"width: {slides.SLIDE_SIZE[0]}" in html and f"height: {slides.SLIDE_SIZE[1]}" in html
    # links to other notebooks point at their decks
    assert not re.search(r'href="\d\d_[a-z0-9_]+\.ipynb', html)


def test_offline_check_can_fail(tmp_path, decks):
    deck = next(iter(decks.values()))
    html = deck.read_text(encoding="utf-8")
    bad = deck.parent / "broken-test.slides.html"
    try:
        bad.write_text(html.replace('src="vendor/requirejs/require.js"',
                                    'src="https://cdnjs.cloudflare.com/ajax/libs/require.js/2.1.10/require.min.js"')
                           .replace("vendor/jquery/dist/jquery.min.js", "vendor/jquery/dist/jquery-missing.js")
                           .replace("</head>", "<style>@import url(https://fonts.googleapis.com/css?family=Lato);"
                                                "</style></head>"), encoding="utf-8")
        problems = "\n".join(slides.offline_problems(bad))
    finally:
        bad.unlink()
    assert "remote reference: https://cdnjs.cloudflare.com" in problems
    assert "missing local file: vendor/jquery/dist/jquery-missing.js" in problems
    assert "remote import in an inline style: https://fonts.googleapis.com" in problems


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_hide_input_shows_only_the_output_in_the_deck(path, decks):
    nb = nbformat.read(path, as_version=4)
    html = decks[path].read_text(encoding="utf-8")
    cells = [c for c in re.split(r'(?=<div class="jp-Cell )', html) if c.startswith('<div class="jp-Cell jp-CodeCell')]
    assert len(cells) == sum(c.cell_type == "code" for c in nb.cells if c.metadata["slideshow"]["slide_type"] != "skip")
    for chunk in cells:
        hidden = f"celltag_{slides.HIDE_INPUT_TAG}" in chunk.split(">", 1)[0]
        assert ("jp-InputArea" in chunk) != hidden


def test_presentation_copy_only_drops_the_continue_markers():
    nb = nbformat.read(NOTEBOOKS[0], as_version=4)
    live = present.live_copy(nb)
    assert [c.source for c in live.cells] == [c.source for c in nb.cells]
    for a, b in zip(nb.cells, live.cells):
        kind = a.metadata.get("slideshow", {}).get("slide_type")
        if kind == "-":
            assert "slide_type" not in b.metadata.get("slideshow", {})
            assert {k: v for k, v in a.metadata.items() if k != "slideshow"} == \
                   {k: v for k, v in b.metadata.items() if k != "slideshow"}
        else:
            assert a.metadata == b.metadata
    assert any(c.metadata.get("slideshow", {}).get("slide_type") == "-" for c in nb.cells)   # nb untouched


#: Longest code cell an instructor can read out on a slide (cells tagged hide-input show no code).
MAX_SLIDE_CODE_LINES = 16
#: Cells allowed to be longer for now, with the reason (the first line of the cell identifies it).
LONG_CODE_ALLOWED: set[tuple[str, str]] = set()   # none now (09's DLS loop became the library's follow)


def long_code_cells(nb, name: str) -> list[str]:
    """Code cells shown on a slide (not skip/notes, not hide-input) longer than MAX_SLIDE_CODE_LINES."""
    found = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or "hide-input" in cell.metadata.get("tags", []):
            continue
        if cell.metadata.get("slideshow", {}).get("slide_type") in ("skip", "notes"):
            continue
        lines = cell.source.splitlines()
        if len(lines) > MAX_SLIDE_CODE_LINES and not any(
                name == n and lines[0].startswith(first) for n, first in LONG_CODE_ALLOWED):
            found.append(f"cell {i}: {len(lines)} lines of code on a slide")
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_no_long_code_cell_on_a_slide(path):
    assert long_code_cells(nbformat.read(path, as_version=4), path.name) == []


def test_long_code_check_can_fail():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("\n".join(f"x{i} = {i}" for i in range(20)),
                                          metadata={"slideshow": {"slide_type": "-"}})]
    assert long_code_cells(nb, "99_x.ipynb") == ["cell 0: 20 lines of code on a slide"]
    nb.cells[0].metadata["tags"] = ["hide-input"]
    assert long_code_cells(nb, "99_x.ipynb") == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_the_import_cell_is_off_the_slide_path(path):
    """The deck starts with ideas, not imports: the first code cell (the imports) is slide_type skip."""
    nb = nbformat.read(path, as_version=4)
    first = next(c for c in nb.cells if c.cell_type == "code")
    assert "import" in first.source and first.metadata["slideshow"]["slide_type"] == "skip"
