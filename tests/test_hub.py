"""A class on a real JupyterHub: three students, nbgitpuller links, the instructor's update.

The test starts a real JupyterHub (PyPI ``jupyterhub``, pinned in environment.txt) with its real
proxy (npm ``configurable-http-proxy``, installed into build/node/ by tools/hubtools.py),
``SimpleLocalProcessSpawner`` with one home directory per student, the dummy authenticator, and
the course's venv as the single-user environment (``jupyterhub-singleuser`` + nbgitpuller). The
instructor's repository is a bare git repository made from this working tree (``file://`` URL).
Then, in headless Chromium (Playwright on Debian's /usr/bin/chromium) through the real login form:

1. three students follow the course's nbgitpuller link (tools/hubtools.py ``nbgitpuller_link``):
   each logs in, gets a server and an own clone in their home, lands on notebook 01, runs all
   cells, and the FK explorer renders and follows a real slider drag;
2. student 1 answers an exercise by typing into its cell, runs it (the check says correct),
   saves, and also keeps a file of their own at a path the instructor is about to use; the
   instructor commits an update (a changed markdown cell in notebook 02, a new file) and pushes;
3. student 1 follows the same link again: the answer is still in notebook 01 (on disk and in the
   browser), the update arrived, and the student's own file is still there under some name:
   nbgitpuller's promise that nothing the student wrote is lost, tested, not assumed;
4. the hub's REST API (a service token with admin scopes) lists exactly three running servers.

Everything binds to 127.0.0.1, the browser's requests to anything else are aborted, every wait
is bounded, and the hub, proxy, single-user servers and kernels are stopped by PID at the end
(also when a step fails); a missing component (Chromium, npm/node for the proxy, jupyterhub,
nbgitpuller, git) fails the test with a message naming it.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest

import hubtools
import nbtools
from browserkit import (CHROMIUM, RUN_ALL, check_fk_explorer, copy_working_tree, launch_chromium,
                        listening_addresses, log_tail, new_context, wait_notebook_open, write_lab_settings)
from hubkit import BIN, LocalHub

pytestmark = pytest.mark.once      # starts servers / runs repo2docker: main pass only

ROOT = nbtools.ROOT
SHOTS = ROOT / "build" / "screenshots"
STUDENTS = ("student1", "student2", "student3")
NB01, NB02 = "notebooks/01_two_worlds.ipynb", "notebooks/02_geometric_ik.ipynb"
TARGET = hubtools.TARGET                       # the clone's folder in each home
EXERCISE = "count = ...   # your answer"       # notebook 01's first exercise cell starts so
ANSWER = "count = 2   # student1: elbow up and elbow down\nnb01.check_solution_count(count)"
NEW_FILE = "handouts/week2.md"                 # what the instructor adds
UPDATE_LINE = "*Update from the instructor: read the law-of-cosines proof before Thursday.*"
GIT_ENV = {"GIT_CONFIG_NOSYSTEM": "1", "GIT_AUTHOR_NAME": "Instructor", "GIT_AUTHOR_EMAIL": "instructor@example.org",
           "GIT_COMMITTER_NAME": "Instructor", "GIT_COMMITTER_EMAIL": "instructor@example.org"}


# ---------------------------------------------------------------------------- components
def missing_components(bin_dir: Path = BIN, chromium: Path = CHROMIUM) -> list[str]:
    """One message per component the hub test cannot find (the proxy is checked by ensure_proxy)."""
    missing = []
    if not chromium.exists():
        missing.append(f"Chromium: {chromium} not found (Debian: apt-get install -y chromium; "
                       "tools/course.py test installs it on Linux)")
    for exe in ("jupyterhub", "jupyterhub-singleuser"):
        if shutil.which(exe, path=str(bin_dir)) is None:
            missing.append(f"{exe}: not found in {bin_dir} (PyPI jupyterhub, pinned in environment.txt)")
    try:
        import nbgitpuller  # noqa: F401
    except ImportError:
        missing.append("nbgitpuller: not importable in the course venv (PyPI nbgitpuller, pinned in environment.txt)")
    if shutil.which("git") is None:
        missing.append("git: not found on PATH (nbgitpuller and the instructor's repository need it)")
    return missing


def require_hub_components() -> Path:
    """The proxy's executable, or a test failure naming what is missing."""
    missing = missing_components()
    try:
        proxy = hubtools.ensure_proxy(ROOT)
    except RuntimeError as exc:
        missing.append(f"configurable-http-proxy: {exc}")
    if missing:
        pytest.fail("the hub test cannot run: " + "; ".join(missing))
    return proxy


def test_a_missing_component_is_named(tmp_path, monkeypatch):
    """The messages the hub test fails with name the missing piece."""
    msgs = missing_components(bin_dir=tmp_path, chromium=tmp_path / "no-chromium")
    assert any(m.startswith("Chromium:") and "no-chromium" in m for m in msgs), msgs
    assert any(m.startswith("jupyterhub-singleuser:") for m in msgs), msgs
    monkeypatch.setenv("PATH", str(tmp_path))        # no npm, no node
    with pytest.raises(RuntimeError, match=r"^(npm|node) not found on PATH.*configurable-http-proxy@"):
        hubtools.ensure_proxy(tmp_path)
    with pytest.raises(ValueError, match="root"):
        hubtools.ensure_proxy(tmp_path / "nowhere")


def test_links_name_the_repository_branch_and_notebook():
    link = hubtools.nbgitpuller_link("http://127.0.0.1:8000/", "file:///srv/course.git", branch="week2")
    assert link.startswith("http://127.0.0.1:8000/hub/user-redirect/git-pull?")
    from urllib.parse import parse_qs, urlsplit
    q = {k: v[0] for k, v in parse_qs(urlsplit(link).query).items()}
    assert q == {"repo": "file:///srv/course.git", "branch": "week2", "targetpath": "ikcourse",
                 "urlpath": "lab/tree/ikcourse/notebooks/01_two_worlds.ipynb"}
    assert (ROOT / "notebooks" / hubtools.FIRST_NOTEBOOK).exists()
    assert hubtools.binder_link("me/ikcourse", "v1") == \
        "https://mybinder.org/v2/gh/me/ikcourse/v1?labpath=notebooks%2F01_two_worlds.ipynb"
    for bad in ("", "me", "a/b/c"):
        with pytest.raises(ValueError, match="github_repo"):
            hubtools.binder_link(bad)
    with pytest.raises(ValueError, match="hub_url"):
        hubtools.nbgitpuller_link("hub.example.edu", "https://github.com/me/ikcourse")


# ---------------------------------------------------------------------------- the instructor's repository
def git(*args: str, cwd: Path, timeout: float = 60) -> str:
    proc = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **GIT_ENV})
    if proc.returncode != 0:
        pytest.fail(f"git {' '.join(args)} failed in {cwd}: {proc.stderr.strip()}")
    return proc.stdout


def make_course_repository(tmp: Path) -> tuple[Path, Path]:
    """A bare repository holding this working tree's files (tracked and new, nothing git-ignored),
    branch main, and the instructor's working clone of it."""
    work = copy_working_tree(ROOT, tmp / "instructor")
    git("init", "-q", "-b", "main", cwd=work)
    git("add", "-A", cwd=work)
    git("commit", "-q", "-m", "The course", cwd=work)
    bare = tmp / "course.git"
    git("clone", "-q", "--bare", str(work), str(bare), cwd=tmp)
    git("remote", "add", "hub", bare.as_uri(), cwd=work)
    return bare, work


def instructor_update(work: Path) -> str:
    """Change a markdown cell of notebook 02, add a new file, commit and push; returns the commit."""
    nb_path = work / NB02
    nb = json.loads(nb_path.read_text(encoding="utf-8"))
    cell = next(c for c in nb["cells"] if c["cell_type"] == "markdown" and "".join(c["source"]).startswith("## "))
    cell["source"] = "".join(cell["source"]).rstrip("\n") + "\n\n" + UPDATE_LINE
    nb_path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    (work / NEW_FILE).parent.mkdir(parents=True, exist_ok=True)
    (work / NEW_FILE).write_text("# Week 2\n\nRead notebook 02 before the lecture.\n", encoding="utf-8")
    git("add", "-A", cwd=work)
    git("commit", "-q", "-m", "Week 2: a note in notebook 02 and the handout", cwd=work)
    git("push", "-q", "hub", "main", cwd=work)
    return git("rev-parse", "HEAD", cwd=work).strip()


# ---------------------------------------------------------------------------- the hub
@pytest.fixture(scope="module")
def hub(tmp_path_factory):
    """A running :class:`hubkit.LocalHub` with the instructor's repository (``hub.bare``, ``hub.work``)."""
    if os.name == "nt":
        pytest.skip("JupyterHub does not run on Windows (its documentation says so): "
                    "the hub test runs on Linux and macOS; the rest of the suite runs here")
    proxy = require_hub_components()
    t0 = time.monotonic()
    tmp = tmp_path_factory.mktemp("hub")
    h = LocalHub(tmp, proxy, lab_args=["--LabApp.expose_app_in_browser=True"])
    h.bare, h.work = make_course_repository(tmp)
    for user in STUDENTS:                                # the lab settings a test needs, in each home
        write_lab_settings(h.home(user) / ".jupyter" / "lab" / "user-settings")
    h.timings = {}
    try:
        h.start()
        h.timings["hub ready"] = time.monotonic() - t0
        yield h
    finally:
        left = h.stop()
        print(f"hub test: {len(h.pids)} processes under the hub stopped")
        assert left == [], f"processes left running after the hub test: {left}"


# ---------------------------------------------------------------------------- the class
def login_and_follow(ctx, hub, user: str, link: str):
    """A page of ``user`` that followed ``link``, logging in through the hub's form on the way."""
    page = ctx.new_page()
    page.goto(link, wait_until="domcontentloaded")
    assert "/hub/login" in page.url, f"a new browser following the link was not sent to the login form: {page.url}"
    page.locator("input[name=username]").fill(user)
    page.locator("input[name=password]").fill(hub.password)
    page.locator("#login_submit, form [type=submit]").first.click()
    return page


def wait_landed(page, hub, user: str, timeout: float = 120_000):
    """Wait until the page shows notebook 01 of the user's clone in JupyterLab, kernel idle."""
    url = re.compile(rf"/user/{user}/lab/tree/{TARGET}/{re.escape(NB01)}")
    try:
        page.wait_for_url(url, timeout=timeout, wait_until="domcontentloaded")
    except Exception:
        pytest.fail(f"{user} did not land on {NB01} within {timeout / 1000:.0f} s; the page is {page.url}:\n"
                    f"{page.locator('body').inner_text()[-1500:]}\nhub log:\n{log_tail(hub.proc)}")
    wait_notebook_open(page, f"{TARGET}/{NB01}", timeout=60_000)


def exercise_index(page) -> int:
    index = page.evaluate("(start) => window.jupyterapp.shell.currentWidget.content.widgets"
                          ".findIndex(c => c.model.sharedModel.getSource().startsWith(start))", EXERCISE.split("...")[0])
    assert index > 0, "notebook 01 has no exercise cell starting with " + EXERCISE
    return index


def answer_exercise(page):
    """Type the answer into the exercise cell, run it (the check says correct), save with Ctrl+S."""
    index = exercise_index(page)
    cell = page.locator(".jp-Notebook .jp-Cell").nth(index)
    cell.scroll_into_view_if_needed()
    editor = cell.locator(".jp-InputArea-editor .cm-content")
    editor.click()
    page.keyboard.press("Control+a")
    lines = ANSWER.split("\n")
    for i, line in enumerate(lines):
        page.keyboard.type(line)
        if i < len(lines) - 1:
            page.keyboard.press("Enter")
            page.keyboard.press("Home")                  # no auto-indent left over
    source = page.evaluate(f"() => window.jupyterapp.shell.currentWidget.content.widgets[{index}].model.sharedModel.getSource()")
    assert source == ANSWER, f"the typed cell reads {source!r}"
    page.keyboard.press("Shift+Enter")
    output = cell.locator(".jp-OutputArea-output")
    deadline = time.monotonic() + 20
    while "Correct" not in " ".join(output.all_inner_texts()):
        if time.monotonic() > deadline:
            pytest.fail(f"the exercise check did not say Correct: {output.all_inner_texts()}")
        time.sleep(0.2)
    page.keyboard.press("Control+s")


def saved_source(path: Path, start: str) -> str | None:
    try:
        nb = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return next(("".join(c["source"]) for c in nb["cells"] if "".join(c["source"]).startswith(start)), None)


def wait_for(predicate, what: str, timeout: float = 20):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f"{what} within {timeout:.0f} s")
        time.sleep(0.2)


def test_three_students_pull_the_course_and_keep_their_work_through_an_update(hub):
    from playwright import sync_api as playwright_api
    base, timings, t0 = hub.base, hub.timings, time.monotonic()
    link = hubtools.nbgitpuller_link(base, hub.bare.as_uri(), branch="main")
    SHOTS.mkdir(parents=True, exist_ok=True)
    with playwright_api.sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            # 1. every student follows the link: login form, spawn, clone, notebook 01 (spawns run in parallel)
            sessions = {}
            for user in STUDENTS:
                ctx, blocked = new_context(browser)
                sessions[user] = (ctx, blocked, login_and_follow(ctx, hub, user, link))
            for user, (ctx, blocked, page) in sessions.items():
                wait_landed(page, hub, user)
                timings[f"{user} on notebook 01"] = time.monotonic() - t0
                hub.remember()
                clone = hub.home(user) / TARGET
                assert (clone / ".git").is_dir() and (clone / NB01).is_file(), f"{user} has no own clone in {clone}"
                page.evaluate(RUN_ALL)
                check_fk_explorer(page, SHOTS, prefix=f"hub_{user}_")
            timings["three ran notebook 01 and dragged"] = time.monotonic() - t0
            clones = {hub.home(u) / TARGET for u in STUDENTS}
            assert len(clones) == 3 and all(git("rev-parse", "HEAD", cwd=c).strip() ==
                                            git("rev-parse", "HEAD", cwd=hub.work).strip() for c in clones)

            # 2. student1 answers an exercise and saves; keeps a file of their own; the instructor pushes an update
            ctx, blocked, page = sessions["student1"]
            answer_exercise(page)
            mine = hub.home("student1") / TARGET / NB01
            wait_for(lambda: saved_source(mine, "count = ") == ANSWER, "student1's answer was not saved to disk")
            own = hub.home("student1") / TARGET / NEW_FILE
            own.parent.mkdir(parents=True, exist_ok=True)
            own.write_text("my own notes for week 2\n", encoding="utf-8")
            commit = instructor_update(hub.work)

            # 3. student1 follows the link again (a fresh tab): the answer stayed, the update arrived
            page.close()
            again = ctx.new_page()
            again.goto(link, wait_until="domcontentloaded")
            wait_landed(again, hub, "student1")
            sessions["student1"] = (ctx, blocked, again)
            clone = hub.home("student1") / TARGET
            assert saved_source(mine, "count = ") == ANSWER, "student1's answer was lost by the pull"
            in_browser = again.evaluate(f"() => window.jupyterapp.shell.currentWidget.content.widgets"
                                        f"[{exercise_index(again)}].model.sharedModel.getSource()")
            assert in_browser == ANSWER, f"JupyterLab shows {in_browser!r} in the exercise cell"
            assert UPDATE_LINE in (clone / NB02).read_text(encoding="utf-8"), "the change to notebook 02 did not arrive"
            assert (clone / NEW_FILE).read_text(encoding="utf-8").startswith("# Week 2"), "the new file did not arrive"
            assert git("merge-base", "--is-ancestor", commit, "HEAD", cwd=clone) == "", "the update is not merged"
            kept = [f for f in (clone / NEW_FILE).parent.iterdir()
                    if f.read_text(encoding="utf-8") == "my own notes for week 2\n"]
            assert kept, f"student1's own {NEW_FILE} is gone: {sorted(f.name for f in (clone / 'handouts').iterdir())}"
            for user in ("student2", "student3"):          # the others did not pull yet: still the first commit
                assert UPDATE_LINE not in (hub.home(user) / TARGET / NB02).read_text(encoding="utf-8")
            timings["update pulled"] = time.monotonic() - t0

            # 4. the hub's REST API: three running servers
            users = hub.api("/users")
            running = sorted(u["name"] for u in users for name, s in (u.get("servers") or {}).items() if s.get("ready"))
            assert running == sorted(STUDENTS), f"running servers according to the hub: {running}"
            hub.remember()
            listening = listening_addresses([hub.proc.pid, *hub.pids])
            public = {pid: ips for pid, ips in listening.items() if ips - {"127.0.0.1"}}
            assert public == {}, f"processes of the hub listen beyond 127.0.0.1: {public}"
            assert sum(1 for ips in listening.values() if ips) >= 5, listening   # hub, proxy, three servers
            for user, (ctx, blocked, page) in sessions.items():
                assert blocked == [], f"{user}'s browser asked the outside world for {blocked[:5]}"
                ctx.close()
        finally:
            browser.close()
    timings["test"] = time.monotonic() - t0
    print(f"hub test timings (s): {json.dumps({k: round(v, 1) for k, v in timings.items()})}")
