"""What ``tools/course.py`` does: the course's virtual environment and its commands.

Standard library only, for Windows, macOS and Linux, run as root or not, from any
directory and from a path with spaces. Every failure a user can meet (no ``venv`` module,
no network while installing, a port in use, JupyterLab already running, a missing tool)
ends in a one-line message starting with ``ikcourse:`` and a non-zero exit, never a
traceback of this script.

Layout: the venv is ``.venv/`` (``IKCOURSE_VENV`` overrides it), made by the Python that
runs ``course.py``; it is (re)installed from ``environment.txt`` + the package only when
those files change (a stamp holds their hash). ``test`` also installs
``tools/test-requirements.txt`` (test-only tools, not course dependencies), then runs a
second pass under a second, newer Python when one is installed (``.venv-3.NN/``).
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOOLS = ROOT / "tools"
NOTEBOOKS = ROOT / "notebooks"
FIRST_NOTEBOOK = "01_two_worlds.ipynb"
REQUIREMENTS = ROOT / "environment.txt"
TEST_REQUIREMENTS = TOOLS / "test-requirements.txt"
from course import SUPPORTED  # noqa: E402  (one list, read by the launcher before anything else)
STAMP = ".ikcourse-installed"
#: pytest marker of tests that run only in the main pass (servers, browsers, new venvs,
#: solutions copies); the second-Python pass runs everything else.
MAIN_PASS_ONLY = "once"
IS_WINDOWS = os.name == "nt"
#: the main pass of a full ``test``: both cores (tests/conftest.py says which tests stay together on
#: one worker and queues the longest first; --no-loadscope-reorder keeps that queue, instead of
#: pytest-xdist's largest-group-first), and the slowest tests listed at the end
MAIN_PASS_ARGS = ["-n", "2", "--dist", "loadgroup", "--no-loadscope-reorder", "--durations=25"]
#: ``test --quick``, the maintainer's loop: the main pass without the tests marked MAIN_PASS_ONLY
QUICK_ARGS = ["-m", f"not {MAIN_PASS_ONLY}", "-n", "2", "--dist", "loadgroup", "--no-loadscope-reorder",
              "--durations=10"]
#: set in the environment of the second-Python pass (which is ``course.py test`` again)
SECOND_PASS_ENV = "IKCOURSE_SECOND_PASS"


class CourseError(Exception):
    """A problem the user can fix; printed as one line, exit status ``code``."""

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


def say(message: str) -> None:
    print(f"ikcourse: {message}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------- the venv
def venv_dir() -> Path:
    """The course's venv: ``IKCOURSE_VENV`` (relative to the repository) or ``.venv``."""
    return (ROOT / os.environ.get("IKCOURSE_VENV", ".venv")).resolve()


def venv_python(venv: Path) -> Path:
    """The interpreter of ``venv`` (``Scripts\\python.exe`` on Windows, ``bin/python`` elsewhere)."""
    return venv / ("Scripts/python.exe" if IS_WINDOWS else "bin/python")


def python_version(python: Path | str) -> tuple[int, int, int] | None:
    """``(major, minor, micro)`` of an interpreter, or None if it does not run."""
    try:
        out = subprocess.run([str(python), "-c", "import sys; print(*sys.version_info[:3])"],
                             capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    try:
        major, minor, micro = (int(v) for v in out.stdout.split())
    except ValueError:
        return None
    return major, minor, micro


def requirement_files(with_tests: bool) -> list[Path]:
    files = [REQUIREMENTS, ROOT / "pyproject.toml"]
    if with_tests and TEST_REQUIREMENTS.exists():
        files.append(TEST_REQUIREMENTS)
    return files


def wanted_stamp(python: Path, with_tests: bool) -> str:
    """Hash of what the venv is installed from (files and interpreter version)."""
    digest = hashlib.sha256()
    for path in requirement_files(with_tests):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(repr(python_version(python)).encode())
    return digest.hexdigest()


def _check_venv_module() -> None:
    try:
        import ensurepip  # noqa: F401
        import venv  # noqa: F401
    except ImportError:
        raise CourseError(_no_venv_message()) from None


def _no_venv_message() -> str:
    v = f"{sys.version_info[0]}.{sys.version_info[1]}"
    return (f"this Python ({sys.executable}) cannot create virtual environments (its venv/ensurepip "
            f"module is missing): on Debian/Ubuntu run 'sudo apt install python{v}-venv', "
            "elsewhere install Python from python.org, then run this again")


def create_venv(venv: Path, what: str = "the course's virtual environment") -> None:
    """Make ``venv`` with the running interpreter (and pip); a failed attempt leaves nothing."""
    _check_venv_module()
    say(f"creating {what} {venv} with Python "
        f"{platform.python_version()} ...")
    try:
        proc = subprocess.run([sys.executable, "-m", "venv", str(venv)], capture_output=True, text=True,
                              timeout=600)
    except subprocess.TimeoutExpired:
        proc = None
    if proc is None or proc.returncode != 0 or not venv_python(venv).exists():
        shutil.rmtree(venv, ignore_errors=True)
        detail = _last_line(proc.stdout + proc.stderr) if proc else "timed out after 600 s"
        if proc is not None and "ensurepip" in (proc.stdout + proc.stderr):
            raise CourseError(_no_venv_message())
        raise CourseError(f"could not create the virtual environment {venv}: {detail}")


def _last_line(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.startswith("WARNING: Location")]
    errors = [ln for ln in lines if ln.startswith("ERROR")]
    return (errors or lines or ["(no output)"])[-1]


def pip_install(python: Path, args: list[str], what: str) -> None:
    """``python -m pip install args``; a failure becomes one line (network problems named)."""
    cmd = [str(python), "-m", "pip", "install", "--disable-pip-version-check", "--quiet", *args]
    try:
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800)
    except subprocess.TimeoutExpired:
        raise CourseError(f"installing {what} took more than 30 minutes; check the network and run again") from None
    if proc.returncode == 0:
        return
    text = proc.stdout + proc.stderr
    offline = re.search(r"(NewConnectionError|Failed to establish|Network is unreachable|Temporary failure in "
                        r"name resolution|Name or service not known|getaddrinfo failed|Connection refused|"
                        r"No matching distribution found|Could not find a version|ConnectTimeout|ReadTimeout)", text)
    if offline:
        raise CourseError(f"could not install {what}: the package index did not answer (no network?). "
                          f"Connect to the internet and run this again. pip said: {_last_line(text)}")
    raise CourseError(f"could not install {what} (pip exit {proc.returncode}): {_last_line(text)}")


def ensure_venv(venv: Path, what: str = "the course's virtual environment") -> Path:
    """``venv``'s interpreter: made when missing, made again when it no longer runs."""
    python = venv_python(venv)
    if python.exists() and python_version(python) is None:
        say(f"the virtual environment {venv} does not run (made by a Python that is gone?): re-creating it")
        shutil.rmtree(venv, ignore_errors=True)
    if not python.exists():
        create_venv(venv, what)
    return python


def setup(with_tests: bool = False, venv: Path | None = None) -> Path:
    """Create / update the venv when needed; return its interpreter. Never touches notebooks."""
    venv = venv or venv_dir()
    python = ensure_venv(venv)
    version = python_version(python)
    if version is None or version[:2] not in SUPPORTED:
        raise CourseError(f"{venv} runs Python {version and '.'.join(map(str, version))}; "
                          f"remove it and run this again with Python 3.11-3.14")
    stamp = venv / STAMP
    want = wanted_stamp(python, with_tests)
    have = stamp.read_text().split() if stamp.exists() else []
    if want in have:
        return python
    say(f"installing environment.txt and the ikcourse package into {venv} (once; a few minutes) ...")
    pip_install(python, ["-r", str(REQUIREMENTS)], "environment.txt")
    pip_install(python, ["--no-deps", "-e", str(ROOT)], "the ikcourse package")
    if with_tests and TEST_REQUIREMENTS.exists():
        pip_install(python, ["-r", str(TEST_REQUIREMENTS)], "tools/test-requirements.txt")
    # both stamps are kept: a test run's install also satisfies plain setup
    stamps = {want}
    if with_tests:
        stamps.add(wanted_stamp(python, False))
    stamp.write_text("\n".join(sorted(stamps)) + "\n")
    return python


def setup_tools(venv: Path, requirements: Path) -> Path:
    """A venv of its own for a tool kept out of the course environment (nbgrader); its interpreter.

    Made with the running Python; installed from ``requirements`` only when that file or the
    interpreter changed (a stamp holds their hash), like :func:`setup`.
    """
    import buildlock      # the tests' two workers may both ask for it first: one makes it, the other waits

    with buildlock.exclusive(venv.with_name(venv.name + ".lock")):
        python = ensure_venv(venv, f"a tools environment for {requirements.name}")
        digest = hashlib.sha256(requirements.read_bytes() + repr(python_version(python)).encode()).hexdigest()
        stamp = venv / STAMP
        if stamp.exists() and digest in stamp.read_text().split():
            return python
        say(f"installing {requirements.name} into {venv} (once; a minute) ...")
        pip_install(python, ["-r", str(requirements)], requirements.name)
        stamp.write_text(digest + "\n")
        return python


# ---------------------------------------------------------------------------- helpers for tests
def ensure_chromium() -> None:
    """Install Debian's chromium for the browser tests when missing (Linux with apt-get only).

    Elsewhere, say so and go on: the browser tests then fail with that message, every other
    test runs. ``IKCOURSE_CHROMIUM`` points the tests at another Chromium.
    """
    chromium = Path(os.environ.get("IKCOURSE_CHROMIUM", "/usr/bin/chromium"))
    if chromium.exists():
        return
    if not sys.platform.startswith("linux") or shutil.which("apt-get") is None:
        say(f"{chromium} is missing and this is not Linux with apt-get, so it is not installed automatically: "
            "the browser tests will fail; install Chromium and set IKCOURSE_CHROMIUM to its path")
        return
    prefix = [] if _is_root() else (["sudo", "-n"] if shutil.which("sudo") else None)
    if prefix is None:
        say("chromium is missing and this user cannot run apt-get: the browser tests will fail "
            "(as root: apt-get update && apt-get install -y chromium)")
        return
    say("installing Debian's chromium for the browser tests (apt-get, at most 10 min) ...")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    try:
        for args in (["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-qq", "chromium"]):
            proc = subprocess.run(prefix + args, env=env, capture_output=True, text=True, timeout=300)
            if proc.returncode != 0:
                raise CourseError(_last_line(proc.stdout + proc.stderr))
    except (CourseError, subprocess.TimeoutExpired, OSError) as exc:
        say(f"could not install chromium ({exc}); the browser tests will fail")


def ensure_node_tools() -> None:
    """The JupyterHub proxy (npm) for the hub test, via tools/hubtools.py when it exists."""
    if not (TOOLS / "hubtools.py").exists():
        return
    sys.path.insert(0, str(TOOLS))
    try:
        import hubtools
        hubtools.ensure_proxy(ROOT)
    except Exception as exc:  # reported; the hub test then fails naming what is missing
        say(f"the JupyterHub proxy could not be set up ({exc}); the hub test will fail")


def _is_root() -> bool:
    return hasattr(os, "geteuid") and os.geteuid() == 0


def run(cmd: list[str | Path], **kwargs) -> int:
    """Run a command in the foreground; Ctrl+C stops it without a traceback here."""
    proc = subprocess.Popen([str(c) for c in cmd], **kwargs)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        try:
            return proc.wait(timeout=30)
        except (KeyboardInterrupt, subprocess.TimeoutExpired):
            proc.kill()
            return 130


# ---------------------------------------------------------------------------- second Python
def candidate_pythons() -> list[Path]:
    """Supported interpreters installed on this machine: on PATH, in pyenv, or via Windows' py."""
    found: list[Path] = []
    for major, minor in SUPPORTED:
        name = f"python{major}.{minor}"
        hit = shutil.which(name)
        if hit:
            found.append(Path(hit))
        pyenv_root = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv"))
        for exe in sorted((pyenv_root / "versions").glob(f"{major}.{minor}.*/bin/{name}")):
            found.append(exe)
    if IS_WINDOWS and shutil.which("py"):
        out = subprocess.run(["py", "-0p"], capture_output=True, text=True, timeout=60)
        found += py_launcher_pythons(out.stdout)
    return found


def py_launcher_pythons(listing: str) -> list:
    r"""The interpreters in the output of Windows' ``py -0p`` (paths may contain spaces).

    >>> py_launcher_pythons(" -V:3.13 *  C:\\Program Files\\Python313\\python.exe\n -V:3.11  C:\\Py\\python.exe")
    [PureWindowsPath('C:/Program Files/Python313/python.exe'), PureWindowsPath('C:/Py/python.exe')]
    """
    from pathlib import PureWindowsPath
    hits = (re.search(r"([A-Za-z]:\\.*python\.exe)\s*$", line, re.I) for line in listing.splitlines())
    return [PureWindowsPath(h.group(1)) for h in hits if h]


def second_python(main_version: tuple[int, int]) -> tuple[Path, tuple[int, int, int]] | None:
    """The newest supported interpreter newer than ``main_version``, or None."""
    best = None
    for exe in candidate_pythons():
        version = python_version(exe)
        if version and version[:2] in SUPPORTED and version[:2] > main_version:
            if best is None or version > best[1]:
                best = (exe.resolve(), version)
    return best


def start_second_python_pass(main_python: Path, log: Path) -> subprocess.Popen | None:
    """Start, in the background, the unit tests, doctests and nbval on every notebook under a
    second, newer Python; its output goes to ``log``. None (after saying so) if there is none.

    It is ``course.py`` itself, run by that interpreter with its folder first on PATH and
    pyenv's shims off it, so the entry point and the setup are tested there too. It runs
    while the main pass runs: the main pass spends much of its time waiting on servers and
    browsers, so the two together take far less than one after the other.
    """
    main_version = python_version(main_python)[:2]
    found = second_python(main_version)
    if found is None:
        say(f"SKIPPED the second-Python pass: no Python newer than {'.'.join(map(str, main_version))} "
            "among 3.11-3.14 is installed (PATH, pyenv, py launcher)")
        return None
    exe, version = found
    tag = f"{version[0]}.{version[1]}"
    say(f"second-Python pass (in the background, output shown after the main pass): {exe} "
        f"(Python {'.'.join(map(str, version))}), venv .venv-{tag}/, tests not marked '{MAIN_PASS_ONLY}'")
    path = os.pathsep.join([str(exe.parent)] + [p for p in os.environ.get("PATH", "").split(os.pathsep)
                                                if p and "pyenv" not in p and Path(p) != exe.parent])
    env = {**os.environ, "IKCOURSE_VENV": f".venv-{tag}", "PATH": path, SECOND_PASS_ENV: "1"}
    env.pop("PYENV_VERSION", None)
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("wb") as out:
        return subprocess.Popen([str(exe), str(TOOLS / "course.py"), "test", "-m", f"not {MAIN_PASS_ONLY}"],
                                cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT)


def finish_second_python_pass(proc: subprocess.Popen | None, log: Path, timeout: float = 3600) -> int:
    """Wait (bounded) for the background pass, print its output; its exit status (0 if none ran)."""
    if proc is None:
        return 0
    try:
        status = proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        status = proc.wait()
        say(f"the second-Python pass did not finish within {timeout:.0f} s and was stopped")
    print(f"\n---------------- second-Python pass ({log.relative_to(ROOT)}) ----------------", flush=True)
    sys.stdout.write(log.read_text(errors="replace"))
    sys.stdout.flush()
    return status or 0


# ---------------------------------------------------------------------------- JupyterLab
def running_labs(python: Path, root_dir: Path) -> list[dict]:
    """Jupyter servers of this venv's runtime dir that serve ``root_dir`` and are alive."""
    code = ("import json, jupyter_server.serverapp as s; "
            "print(json.dumps(list(s.list_running_servers())))")
    try:
        out = subprocess.run([str(python), "-c", code], capture_output=True, text=True, timeout=60)
        servers = json.loads(out.stdout or "[]")
    except (OSError, ValueError, subprocess.TimeoutExpired):
        return []
    mine = []
    for server in servers:
        try:
            same = Path(server.get("root_dir", "")).resolve() == root_dir.resolve()
        except OSError:
            same = False
        if same:
            mine.append(server)
    return mine


def lab(python: Path, root_dir: Path, notebook: str, args: list[str]) -> int:
    """JupyterLab on ``root_dir`` opening ``notebook``; says where one already runs."""
    new = "--new" in args
    args = [a for a in args if a != "--new"]
    if not new:
        for server in running_labs(python, root_dir):
            url = server.get("url", "").rstrip("/")
            token = server.get("token")
            full = f"{url}/lab/tree/{notebook}" + (f"?token={token}" if token else "")
            say(f"JupyterLab is already running for {root_dir.name}/ (pid {server.get('pid')}): open {full} "
                "- or stop it (Ctrl+C in its window) first; --new starts another one anyway")
            return 0
    cmd = [python, "-m", "jupyterlab", f"--ServerApp.root_dir={root_dir}"]
    if _is_root():
        cmd.append("--allow-root")   # JupyterLab refuses to run as root without it
    # the file to open, relative to the root dir: Lab's file_to_run
    return run(cmd + args + [str(root_dir / notebook)], cwd=ROOT)


# ---------------------------------------------------------------------------- commands
def use_reproducible_env(python: Path) -> None:
    """Give the test processes (and the kernels they start) the floating-point settings that
    the stored outputs are made with (``nbtools.reproducible_env``: the same numpy SIMD level
    and OpenBLAS kernels on every x86-64 machine); asked of the venv's numpy."""
    code = "import json, nbtools; print(json.dumps(nbtools.reproducible_env()))"
    proc = subprocess.run([str(python), "-c", code], cwd=TOOLS, capture_output=True, text=True)
    if proc.returncode == 0:
        os.environ.update(json.loads(proc.stdout))


def quick_args(args: list[str]) -> list[str] | None:
    """pytest's arguments for ``test --quick [ARGS]`` (None when ``--quick`` is not the first).

    Every test except the ones marked ``once`` (servers, browsers, new venvs, solutions copies,
    PDFs, nbgrader), on both cores: every notebook is still executed once and checked by strict
    nbval and the freshness test.

    Examples
    --------
    >>> quick_args(["--quick", "-x"])[:2], quick_args(["--quick", "-x"])[-1]
    (['-m', 'not once'], '-x')
    >>> quick_args(["tests/test_arm.py"]) is None
    True
    """
    if args[:1] != ["--quick"]:
        return None
    return [*QUICK_ARGS, *args[1:]]


def command_test(args: list[str]) -> int:
    quick = quick_args(args)
    if quick is not None:                     # no browser or node tools needed: none of it starts one
        python = setup(with_tests=True)
        use_reproducible_env(python)
        return run([python, "-m", "pytest", *quick], cwd=ROOT)
    if os.environ.get(SECOND_PASS_ENV):   # run by start_second_python_pass: no servers, no browsers
        python = setup()
        use_reproducible_env(python)
        return run([python, "-m", "pytest", *args], cwd=ROOT)
    python = setup(with_tests=True)
    use_reproducible_env(python)
    ensure_chromium()
    ensure_node_tools()
    if args:                                  # a developer's selection: the main pass only
        return run([python, "-m", "pytest", *args], cwd=ROOT)
    log = ROOT / "build" / "second-python.log"
    background = start_second_python_pass(python, log)
    status = run([python, "-m", "pytest", *MAIN_PASS_ARGS], cwd=ROOT)
    if status == 130 and background is not None:  # Ctrl+C: stop the background pass too
        background.kill()
    second = finish_second_python_pass(background, log)
    if status or second:
        say(f"FAILED: main pass exit {status}, second-Python pass exit {second}")
    return status or second


def main(argv: list[str]) -> int:
    """Dispatch ``course.py COMMAND [ARGS]``; exit status of what ran."""
    if not argv or argv[0] in {"-h", "--help", "help"}:
        import course  # its docstring is the usage
        print(course.__doc__)
        return 0 if argv else 2
    command, args = argv[0], argv[1:]
    try:
        if command == "setup":
            setup()
            return 0
        if command == "test":
            return command_test(args)
        if command == "lab":
            return lab(setup(), NOTEBOOKS, FIRST_NOTEBOOK, args)
        if command == "present":
            python = setup()
            notebook = FIRST_NOTEBOOK
            if args and args[0].endswith(".ipynb"):
                notebook, args = Path(args[0]).name, args[1:]
            status = run([python, TOOLS / "present.py"], cwd=ROOT, stdout=subprocess.DEVNULL)
            return status or lab(python, ROOT / "build" / "live", notebook, args)
        scripts = {"execute": ["nbtools.py", "execute"], "check": ["nbtools.py", "check"],
                   "slides": ["slides.py"], "solutions": ["solutions.py"], "nav": ["nav.py"],
                   "pdf": ["pdf.py"], "grade": ["grading.py"]}
        if command in scripts:
            python = setup()
            script, *rest = scripts[command]
            return run([python, TOOLS / script, *rest, *args], cwd=ROOT)
        if command == "bench":
            python = setup()
            status = 0
            for bench in sorted((ROOT / "benchmarks").glob("bench_*.py")):
                status = run([python, bench, *args], cwd=ROOT) or status
            return status
    except CourseError as exc:
        say(str(exc))
        return exc.code
    except KeyboardInterrupt:
        say("interrupted")
        return 130
    say(f"unknown command {command!r}; 'python3 tools/course.py help' lists them")
    return 2
