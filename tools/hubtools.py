"""What a class on a JupyterHub needs from this repository: the hub's proxy and the course's links.

Usage (from anywhere; standard library only, Windows, macOS and Linux)::

    python tools/hubtools.py proxy      # install the pinned configurable-http-proxy, print its path
    python tools/hubtools.py link HUB_URL REPO_URL [--branch main] [--notebook 01_two_worlds.ipynb]

* :func:`ensure_proxy` installs JupyterHub's proxy (npm ``configurable-http-proxy``, pinned in
  :data:`PROXY_VERSION`) into the git-ignored ``build/node/``, once, and again only when the pin
  changes. ``tools/course.py test`` and ``tests/test_hub.py`` call it.
* :func:`nbgitpuller_link` and :func:`binder_link` spell the two links of the README's section
  "Teaching a class with ikcourse".
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import urllib.parse
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROXY_PACKAGE = "configurable-http-proxy"
#: The npm release of JupyterHub's proxy (jupyterhub 6.1.1 works with the 5.x series).
PROXY_VERSION = "5.3.0"
#: Where the course clones itself in a student's home (nbgitpuller's ``targetpath``).
TARGET = "ikcourse"
FIRST_NOTEBOOK = "01_two_worlds.ipynb"


def proxy_executable(root: Path) -> Path:
    """The path where :func:`ensure_proxy` puts the proxy's executable under ``root``.

    Examples
    --------
    >>> proxy_executable(Path("course")).parts[-4:-1]
    ('node', 'node_modules', '.bin')
    """
    name = PROXY_PACKAGE + (".cmd" if os.name == "nt" else "")
    return Path(root) / "build" / "node" / "node_modules" / ".bin" / name


def ensure_proxy(root: Path, timeout: float = 300) -> Path:
    """Install the pinned ``configurable-http-proxy`` into ``root/build/node`` and return its executable.

    Nothing is downloaded when that release is already there (a stamp file holds the pin); a
    changed :data:`PROXY_VERSION` re-installs. Needs ``npm`` (and ``node`` to run the proxy).

    Parameters
    ----------
    root : pathlib.Path
        The repository (``build/`` in it is git-ignored).
    timeout : float
        Seconds ``npm install`` may take before it counts as failed.

    Returns
    -------
    pathlib.Path
        ``build/node/node_modules/.bin/configurable-http-proxy`` (``.cmd`` on Windows).

    Raises
    ------
    ValueError
        If ``root`` is not an existing folder or ``timeout`` is not positive.
    RuntimeError
        One line saying what is missing: npm or node not on PATH, or the install failed.

    Examples
    --------
    >>> exe = ensure_proxy(ROOT)            # doctest: +SKIP
    >>> exe.name                            # doctest: +SKIP
    'configurable-http-proxy'
    """
    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"root: {root} is not a folder")
    if not timeout > 0:
        raise ValueError(f"timeout: must be positive, got {timeout!r}")
    node_dir = root / "build" / "node"
    exe, stamp = proxy_executable(root), node_dir / ".ikcourse-proxy-version"
    if exe.exists() and stamp.exists() and stamp.read_text(encoding="utf-8").strip() == PROXY_VERSION:
        return exe
    npm, node = shutil.which("npm"), shutil.which("node")
    if npm is None or node is None:
        raise RuntimeError(f"{'npm' if npm is None else 'node'} not found on PATH: JupyterHub's proxy "
                           f"({PROXY_PACKAGE}@{PROXY_VERSION}) is installed with npm and runs on node; "
                           "install Node.js (https://nodejs.org), which brings both")
    node_dir.mkdir(parents=True, exist_ok=True)
    stamp.unlink(missing_ok=True)
    (node_dir / "package.json").write_text(json.dumps(
        {"name": "ikcourse-hub-tools", "private": True, "description": "written by tools/hubtools.py",
         "dependencies": {PROXY_PACKAGE: PROXY_VERSION}}, indent=2) + "\n", encoding="utf-8")
    print(f"installing {PROXY_PACKAGE}@{PROXY_VERSION} with npm into {node_dir} ...", file=sys.stderr, flush=True)
    try:
        proc = subprocess.run([npm, "install", "--no-audit", "--no-fund", "--omit=dev", "--prefix", str(node_dir)],
                              capture_output=True, text=True, timeout=timeout, cwd=node_dir)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"npm install {PROXY_PACKAGE}@{PROXY_VERSION} took more than {timeout:.0f} s "
                           "(no network?)") from None
    if proc.returncode != 0 or not exe.exists():
        last = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise RuntimeError(f"npm install {PROXY_PACKAGE}@{PROXY_VERSION} into {node_dir} failed "
                           f"(exit {proc.returncode}): {last}")
    stamp.write_text(PROXY_VERSION + "\n", encoding="utf-8")
    return exe


def nbgitpuller_link(hub_url: str, repo_url: str, branch: str = "main",
                     notebook: str = FIRST_NOTEBOOK, targetpath: str = TARGET) -> str:
    """The nbgitpuller link that gives every student their own copy of the course, opened on ``notebook``.

    Following it logs the student in (if needed), starts their server, clones ``repo_url`` into
    ``~/<targetpath>`` the first time and merges the instructor's new commits the next times
    (the student's edits are kept), then opens ``notebooks/<notebook>`` in JupyterLab.

    Parameters
    ----------
    hub_url : str
        The hub's address, e.g. ``https://hub.example.edu`` (a trailing ``/`` is ignored).
    repo_url : str
        The course's git repository as the single-user servers can reach it.
    branch : str
        The branch to follow.
    notebook : str
        The notebook to open, a file name in ``notebooks/``.
    targetpath : str
        The folder in each student's home.

    Returns
    -------
    str
        ``<hub>/hub/user-redirect/git-pull?repo=...&branch=...&urlpath=lab/tree/<targetpath>/notebooks/<notebook>&targetpath=...``

    Raises
    ------
    ValueError
        If an argument is empty or ``hub_url`` is not an http(s) address.

    Examples
    --------
    >>> nbgitpuller_link("https://hub.example.edu", "https://github.com/me/ikcourse")
    'https://hub.example.edu/hub/user-redirect/git-pull?repo=https%3A%2F%2Fgithub.com%2Fme%2Fikcourse&branch=main&urlpath=lab%2Ftree%2Fikcourse%2Fnotebooks%2F01_two_worlds.ipynb&targetpath=ikcourse'
    """
    for name, value in (("hub_url", hub_url), ("repo_url", repo_url), ("branch", branch),
                        ("notebook", notebook), ("targetpath", targetpath)):
        if not isinstance(value, str) or not value.strip():
            raise ValueError(f"{name}: must be a non-empty string, got {value!r}")
    if urllib.parse.urlsplit(hub_url).scheme not in ("http", "https"):
        raise ValueError(f"hub_url: must start with http:// or https://, got {hub_url!r}")
    query = urllib.parse.urlencode({"repo": repo_url, "branch": branch,
                                    "urlpath": f"lab/tree/{targetpath}/notebooks/{notebook}",
                                    "targetpath": targetpath})
    return f"{hub_url.rstrip('/')}/hub/user-redirect/git-pull?{query}"


def binder_link(github_repo: str, ref: str = "HEAD", notebook: str = FIRST_NOTEBOOK,
                binder_url: str = "https://mybinder.org") -> str:
    """The Binder link that builds the repository (``binder/``) and opens ``notebooks/<notebook>`` in JupyterLab.

    Parameters
    ----------
    github_repo : str
        ``owner/name`` on GitHub.
    ref : str
        A branch, tag or commit (``HEAD``: the default branch).
    notebook : str
        The notebook to open, a file name in ``notebooks/``.
    binder_url : str
        The BinderHub.

    Returns
    -------
    str
        ``<binder>/v2/gh/<owner>/<name>/<ref>?labpath=notebooks%2F<notebook>``

    Raises
    ------
    ValueError
        If ``github_repo`` is not ``owner/name`` or an argument is empty.

    Examples
    --------
    >>> binder_link("me/ikcourse")
    'https://mybinder.org/v2/gh/me/ikcourse/HEAD?labpath=notebooks%2F01_two_worlds.ipynb'
    """
    if not isinstance(github_repo, str) or github_repo.count("/") != 1 or "" in github_repo.split("/"):
        raise ValueError(f"github_repo: must be 'owner/name', got {github_repo!r}")
    for name, value in (("ref", ref), ("notebook", notebook), ("binder_url", binder_url)):
        if not isinstance(value, str) or not value.strip():
            raise ValueError(f"{name}: must be a non-empty string, got {value!r}")
    query = urllib.parse.urlencode({"labpath": f"notebooks/{notebook}"})
    return f"{binder_url.rstrip('/')}/v2/gh/{github_repo}/{ref}?{query}"


def main(argv: list[str]) -> int:
    """Command line: ``proxy`` or ``link`` (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("proxy", help="install the pinned configurable-http-proxy into build/node, print its path")
    link = sub.add_parser("link", help="print the nbgitpuller link of the course")
    link.add_argument("hub_url")
    link.add_argument("repo_url")
    link.add_argument("--branch", default="main")
    link.add_argument("--notebook", default=FIRST_NOTEBOOK)
    args = parser.parse_args(argv)
    try:
        if args.command == "proxy":
            print(ensure_proxy(ROOT))
        else:
            print(nbgitpuller_link(args.hub_url, args.repo_url, args.branch, args.notebook))
    except (RuntimeError, ValueError) as exc:
        print(f"hubtools: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
