"""Navigation: README's index and every notebook's prev/next links are generated and unbroken."""

import re
import shutil

import nbformat
import pytest

import nav
import nbtools

ROOT = nbtools.ROOT
NOTEBOOKS = nbtools.notebook_paths()
README = ROOT / "README.md"


def test_navigation_is_up_to_date():
    stale = [str(p.relative_to(ROOT)) for p in nav.stale()]
    assert stale == [], f"navigation is stale in {stale}: run python3 tools/course.py nav (then tools/course execute)"


def test_readme_index_lists_every_notebook_and_nothing_else():
    text = README.read_text()
    assert text.count(nav.INDEX_START) == 1 and text.count(nav.INDEX_END) == 1
    index = text.split(nav.INDEX_START)[1].split(nav.INDEX_END)[0]
    linked = re.findall(r"\]\(notebooks/([^)]+)\)", index)
    assert linked == [p.name for p in NOTEBOOKS]
    # the index sits in the README's notebook section
    assert text.index("## The notebooks") < text.index(nav.INDEX_START) < text.index("## The package")


def test_no_broken_links():
    bad = nav.broken_links(README) + [b for p in NOTEBOOKS for b in nav.broken_links(p)]
    assert bad == []


@pytest.mark.parametrize("k", range(len(NOTEBOOKS)), ids=[p.name for p in NOTEBOOKS])
def test_prev_and_next_links(k):
    nb = nbformat.read(NOTEBOOKS[k], as_version=4)
    top = nb.cells[1]
    assert top.get("id") == nav.NAV_ID and top.metadata["slideshow"]["slide_type"] == "skip"
    targets = nav.links(top.source)
    for j, p in enumerate(NOTEBOOKS):
        assert (p.name in targets) == (j != k)      # contents: every other notebook
    nxt = nb.cells[nav.next_cell_index(nb, NOTEBOOKS[k].name)]
    if k + 1 < len(NOTEBOOKS):
        assert top.source.splitlines()[1].endswith(f"]({NOTEBOOKS[k + 1].name}) →")
        assert NOTEBOOKS[k + 1].name in nav.links(nxt.source)
        assert nav.links(nxt.source).count(NOTEBOOKS[k + 1].name) == 1, "Next link duplicated"
    if k > 0:
        assert NOTEBOOKS[k - 1].name in nav.links(nxt.source)
        assert top.source.splitlines()[1].startswith(f"← [{NOTEBOOKS[k - 1].name[:2]} · ")


def _fake_course(tmp_path, n=3):
    """n copies of notebook 01 renamed 01.., with their own titles and a "## Next" cell each."""
    src = nbformat.read(NOTEBOOKS[0], as_version=4)
    paths = []
    for i in range(1, n + 1):
        nb = nbformat.read(NOTEBOOKS[0], as_version=4)
        nb.cells = [c for c in src.cells if c.get("id") != nav.NAV_ID]
        nb.cells[0].source = f"# {i:02d} · Topic {i}\n\nbody"
        i_next = nav.next_cell_index(nb, "x")
        nb.cells[i_next].source = (f"## Next\n\n[{i + 1:02d} · Topic](t{i + 1}.ipynb): onwards." if i == 1
                                   else "## Next\n\nThat is all for now.")
        path = tmp_path / "notebooks" / f"{i:02d}_t{i}.ipynb"
        path.parent.mkdir(exist_ok=True)
        nbformat.write(nb, path)
        paths.append(path)
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\n## The notebooks\n\n{nav.INDEX_START}\nold\n{nav.INDEX_END}\n\nrest\n")
    return paths, readme


def test_generator_is_idempotent_and_integrates_the_authors_next_cell(tmp_path):
    paths, readme = _fake_course(tmp_path)
    first = nav.stale(paths, readme)
    assert set(first) == {*paths, readme}
    for p, text in first.items():
        p.write_text(text)
    assert nav.stale(paths, readme) == {}
    entries = nav.course(paths)
    nbs = [nbformat.read(p, as_version=4) for p in paths]
    # 01's author linked "t2.ipynb", not the real 02: the tool adds the real one; 02 and 03 get it too
    nxt = [nb.cells[nav.next_cell_index(nb, "x")].source for nb in nbs]
    assert "Next: [02 · Topic 2](02_t2.ipynb) →" in nxt[0] and "Previous" not in nxt[0]
    assert nxt[1].startswith("## Next\n\nThat is all for now.\n\n<!-- nav -->\n← Previous: [01 · Topic 1](01_t1.ipynb)")
    assert "Next: [03 · Topic 3](03_t3.ipynb) →" in nxt[1]
    assert "Next:" not in nxt[2]
    assert nbs[1].cells[1].source.splitlines()[1] == "← [01 · Topic 1](01_t1.ipynb) | [03 · Topic 3](03_t3.ipynb) →"
    assert "**02**" in nbs[1].cells[1].source
    assert nav.index_source(entries) in readme.read_text() and "rest" in readme.read_text()
    # a renamed title propagates; removing a notebook is noticed
    nb = nbs[2]
    nb.cells[0].source = "# 03 · Renamed\n\nbody"
    nbformat.write(nb, paths[2])
    assert set(nav.stale(paths, readme)) == {paths[0], paths[1], readme}   # their links name it
    assert set(nav.stale(paths[:2], readme)) == {paths[0], paths[1], readme}


def test_broken_links_and_bad_notebooks_are_caught(tmp_path):
    paths, readme = _fake_course(tmp_path, n=2)
    nb = nbformat.read(paths[1], as_version=4)
    nb.cells[2].source += "\n\nSee [the lecture](../docs/lecture.pdf#page=3), [web](https://example.org), [top](#top)."
    nbformat.write(nb, paths[1])
    assert nav.broken_links(paths[1]) == ["02_t2.ipynb cell 2: link to ../docs/lecture.pdf#page=3 (no such file)"]
    assert nav.broken_links(paths[0]) == ["01_t1.ipynb cell 0: link to t2.ipynb (no such file)"
                                         .replace("cell 0", f"cell {nav.next_cell_index(nbformat.read(paths[0], as_version=4), 'x')}")]
    nb.cells = [c for c in nb.cells if not c.source.startswith("## Next")]
    nbformat.write(nb, paths[1])
    with pytest.raises(ValueError, match="no markdown cell starting with '## Next'"):
        nav.stale(paths, readme)
    readme.write_text("no markers")
    shutil.copy(paths[0], paths[1])
    with pytest.raises(ValueError, match="exactly one"):
        nav.stale(paths[:1], readme)
