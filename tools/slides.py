"""Offline reveal.js slide decks of every course notebook.

Usage (from the repository root, inside the course's venv)::

    python tools/slides.py [--out build/slides] [NOTEBOOK ...]

With no notebook given, every ``notebooks/*.ipynb`` is exported. Each notebook becomes
``<out>/NN_name.slides.html``; open it in a browser straight from disk (file://), no network
needed. nbconvert's defaults load reveal.js, require.js, jQuery, MathJax and the widget
renderer from CDNs; here the same releases are fetched from the npm registry at build time
(``npm pack``, cached as tarballs in ``build/npm-cache/``) and unpacked into ``<out>/vendor/``.
Both folders are git-ignored: nothing fetched is committed.

The deck is laid out for a 1280x720 projector (reveal.js's design size is set to exactly
that, so nothing is scaled); code cells tagged ``hide-input`` show only their output (for a
figure whose plotting code would not fit on the slide with it). Speaker notes (``notes`` cells) go to reveal's speaker view
(press ``s``); ``skip`` cells (the navigation bar) are left out.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import buildlock  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_GLOB = "notebooks/*.ipynb"
#: the second-Python pass of ``tools/course.py test`` runs at the same time as the main pass:
#: its decks (tests/test_slides.py) go to a folder of their own
BUILD = ROOT / "build" / ("second-pass" if os.environ.get("IKCOURSE_SECOND_PASS") else ".")
DEFAULT_OUT = (BUILD / "slides").resolve()
NPM_CACHE = (BUILD / "npm-cache").resolve()
TEMPLATE_DIR = Path(__file__).resolve().parent / "slides_template"
SLIDE_SIZE = (1280, 720)
HIDE_INPUT_TAG = "hide-input"

#: npm package -> (version, folder under vendor/). Versions are the ones nbconvert 7.18's
#: templates ask for (reveal.js 4.0.2, MathJax 2.7.7, require.js 2.1.10, jQuery 2.2.4), the
#: html-manager for ipywidgets 8 state, and the jupyter-matplotlib matching ipympl 0.10.0.
ASSETS = {
    "reveal.js": ("4.0.2", "reveal.js"),
    "requirejs": ("2.1.10", "requirejs"),
    "jquery": ("2.2.4", "jquery"),
    "mathjax": ("2.7.7", "mathjax"),
    "@jupyter-widgets/html-manager": ("1.0.7", "html-manager"),
    "jupyter-matplotlib": ("0.12.0", "jupyter-matplotlib"),
}
#: What the deck loads, relative to the deck's folder.
URLS = {
    "reveal_url_prefix": "vendor/reveal.js",
    "require_js_url": "vendor/requirejs/require.js",
    "jquery_url": "vendor/jquery/dist/jquery.min.js",
    "mathjax_url": "vendor/mathjax/MathJax.js?config=TeX-AMS_CHTML-full,Safe",
    "widget_renderer_url": "vendor/html-manager/dist/embed-amd.js",
}
# MathJax's npm package ships every output format, font and an unpacked copy (~60 MB);
# CommonHTML with TeX fonts in woff is all a deck uses.
_MATHJAX_SKIP = re.compile(r"^package/(unpacked|test|docs|localization/(?!en)|fonts/HTML-CSS/(?!TeX/woff)"
                           r"|jax/output/(SVG|HTML-CSS|NativeMML|PreviewHTML|PlainSource))")


def _tarball_name(package: str, version: str) -> str:
    return f"{package.lstrip('@').replace('/', '-')}-{version}.tgz"


def fetch_assets(cache: Path = NPM_CACHE, timeout: int = 300) -> dict[str, Path]:
    """The npm tarballs of :data:`ASSETS`, downloaded once with ``npm pack`` into ``cache``."""
    cache.mkdir(parents=True, exist_ok=True)
    tarballs = {pkg: cache / _tarball_name(pkg, ver) for pkg, (ver, _) in ASSETS.items()}
    missing = [f"{pkg}@{ASSETS[pkg][0]}" for pkg, tgz in tarballs.items() if not tgz.exists()]
    if missing:
        npm = shutil.which("npm")
        if npm is None:
            raise RuntimeError("npm is needed once to fetch the deck's JavaScript (reveal.js, MathJax, ...): "
                               "install Node.js/npm, or copy a build/npm-cache/ from another machine")
        print(f"fetching from the npm registry: {', '.join(missing)}", flush=True)
        proc = subprocess.run([npm, "pack", "--silent", "--pack-destination", str(cache), *missing],
                              capture_output=True, text=True, timeout=timeout)
        if proc.returncode != 0:
            raise RuntimeError(f"npm pack failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    for pkg, tgz in tarballs.items():
        if not tgz.exists():
            raise RuntimeError(f"npm pack did not produce {tgz.name}")
    return tarballs


def unpack_assets(out: Path, cache: Path = NPM_CACHE) -> Path:
    """Unpack the cached tarballs into ``out/vendor`` (once) and put jupyter-matplotlib beside the decks."""
    vendor = out / "vendor"
    tarballs = fetch_assets(cache)
    with buildlock.exclusive(out / ".assets.lock"):          # another process may be unpacking too
        for pkg, tgz in tarballs.items():
            version, folder = ASSETS[pkg]
            dest = vendor / folder
            stamp = dest / ".ikcourse-version"
            if stamp.exists() and stamp.read_text() == version:
                continue
            shutil.rmtree(dest, ignore_errors=True)
            dest.mkdir(parents=True)
            with tarfile.open(tgz) as tar:
                members = [m for m in tar.getmembers() if m.name.startswith("package/") and (m.isfile() or m.isdir())
                           and not (pkg == "mathjax" and _MATHJAX_SKIP.match(m.name))]
                for m in members:
                    m.name = m.name[len("package/"):]
                tar.extractall(dest, members=[m for m in members if m.name], filter="data")
            stamp.write_text(version)
        # The widget renderer asks require.js for "jupyter-matplotlib", which resolves next to the deck;
        # rewritten only when it differs (a deck open in another process may be reading it)
        renderer, beside = (vendor / "jupyter-matplotlib" / "dist" / "index.js").read_bytes(), out / "jupyter-matplotlib.js"
        if not beside.exists() or beside.read_bytes() != renderer:
            buildlock.write_atomic(beside, renderer)
    return vendor


def exporter():
    """nbconvert's SlidesExporter, configured for offline decks at 1280x720."""
    from nbconvert import SlidesExporter
    from traitlets.config import Config

    c = Config()
    for key, value in URLS.items():
        setattr(c.SlidesExporter, key, value)
    c.SlidesExporter.extra_template_basedirs = [str(TEMPLATE_DIR)]
    c.SlidesExporter.template_name = "ikreveal"
    c.SlidesExporter.reveal_theme = "white"   # the only theme whose fonts are local (others @import Google Fonts)
    c.SlidesExporter.reveal_transition = "none"
    c.SlidesExporter.reveal_number = "c/t"
    # a figure cell tagged "hide-input" shows only its figure in the deck (Jupyter Book's tag)
    c.TagRemovePreprocessor.enabled = True
    c.TagRemovePreprocessor.remove_input_tags = {HIDE_INPUT_TAG}
    c.SlidesExporter.reveal_width = str(SLIDE_SIZE[0])
    c.SlidesExporter.reveal_height = str(SLIDE_SIZE[1])
    return SlidesExporter(config=c)


def deck_path(notebook: Path, out: Path = DEFAULT_OUT) -> Path:
    """Where the deck of ``notebook`` is written."""
    return out / f"{notebook.stem}.slides.html"


def _source_hash(notebook: Path) -> str:
    h = hashlib.sha256(notebook.read_bytes())
    for f in [Path(__file__), *sorted(TEMPLATE_DIR.rglob("*"))]:
        if f.is_file():
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def build(notebooks: list[Path] | None = None, out: Path = DEFAULT_OUT, force: bool = True) -> list[Path]:
    """Export ``notebooks`` (default: all) to offline decks in ``out``; returns the deck paths.

    With ``force=False`` a deck already built from the same notebook and the same exporter
    (a hash stored at its end) is kept; the tests use this to build once for several checks.
    """
    notebooks = notebooks or sorted(ROOT.glob(NOTEBOOK_GLOB))
    out.mkdir(parents=True, exist_ok=True)
    unpack_assets(out)
    exp = None
    decks = []
    for nb in notebooks:
        deck, stamp = deck_path(nb, out), f"<!-- ikcourse deck of {nb.name}: {_source_hash(nb)} -->\n"
        with buildlock.exclusive(out / f".{deck.name}.lock"):   # one process builds it, the other reuses it
            if not force and deck.exists() and deck.read_text(encoding="utf-8").endswith(stamp):
                decks.append(deck)
                continue
            exp = exp or exporter()
            body, _ = exp.from_filename(str(nb))
            # a link to another notebook ("## Next", the navigation) points at that notebook's deck
            body = NOTEBOOK_LINK.sub(lambda m: 'href="' + m.group(1) + ".slides.html" + (m.group(2) or "") + '"', body)
            buildlock.write_atomic(deck, body.rstrip("\n") + "\n" + stamp)
        decks.append(deck)
    return decks


REMOTE = re.compile(r"^(https?:)?//", re.I)
NOTEBOOK_LINK = re.compile(r'href="(\d\d_[a-z0-9_]+)\.ipynb(#[^"]*)?"')
CSS_REMOTE = re.compile(r"(@import\s+(url\()?\s*[\"']?|url\(\s*[\"']?)((https?:)?//[^\"')\s;]+)", re.I)


def deck_references(html: str) -> list[str]:
    """Every script, stylesheet and module a deck loads (src/href of script and link tags,
    require.js module names, the widget renderer, MathJax)."""
    refs = re.findall(r"<script\b[^>]*\bsrc\s*=\s*[\"']([^\"']+)", html, re.I)
    refs += re.findall(r"<link\b[^>]*\bhref\s*=\s*[\"']([^\"']+)", html, re.I)
    refs += re.findall(r"var widgetRendererSrc = '([^']+)'", html)
    refs += re.findall(r"import\s+\w+\s+from\s+'([^']+)'", html)
    for block in re.findall(r"require\(\s*\{.*?\},\s*\[(.*?)\]", html, re.S):
        refs += re.findall(r"\"([^\"]+)\"", block)
    return refs


def offline_problems(deck: Path) -> list[str]:
    """What a deck would need the network (or a missing local file) for; empty when it is self-contained."""
    problems = []
    for ref in deck_references(deck.read_text(encoding="utf-8")):
        if ref.startswith("data:"):
            continue
        if REMOTE.match(ref):
            problems.append(f"remote reference: {ref}")
            continue
        local = ref.split("?")[0].split("#")[0]
        target = deck.parent / local
        if not target.exists():
            problems.append(f"missing local file: {ref}")
        elif target.suffix == ".css":
            problems += [f"remote import in {ref}: {m.group(3)}" for m in CSS_REMOTE.finditer(target.read_text())]
    problems += [f"remote import in an inline style: {m.group(3)}"
                 for css in re.findall(r"<style[^>]*>(.*?)</style>", deck.read_text(encoding="utf-8"), re.S)
                 for m in CSS_REMOTE.finditer(css)]
    return problems


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("notebooks", nargs="*", type=Path)
    args = parser.parse_args(argv)
    decks = build([p.resolve() for p in args.notebooks] or None, args.out.resolve())
    bad = 0
    for deck in decks:
        problems = offline_problems(deck)
        bad += bool(problems)
        rel = deck.relative_to(ROOT) if deck.is_relative_to(ROOT) else deck
        print(f"wrote {rel}" + "".join(f"\n  {p}" for p in problems))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
