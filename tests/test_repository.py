"""Repository conventions: CI runs README's test command, pins, import hygiene."""

import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def readme_commands():
    block = re.search(r"<!-- setup-commands -->\s*```bash\n(.*?)```", README, re.S)
    assert block, "README lost its setup-commands block"
    return [line.split("#")[0].strip() for line in block.group(1).splitlines()
            if line.strip() and not line.startswith("#")]


def test_readme_has_exactly_two_setup_commands_and_ci_runs_the_second():
    commands = readme_commands()
    assert len(commands) == 2, commands
    assert "lab" in commands[0] and "test" in commands[1]
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if line.strip() and not line.startswith("#") and not line.startswith(("set ", "cd "))]
    assert ci == [commands[1]]


def test_environment_is_fully_pinned():
    lines = [ln.strip() for ln in (ROOT / "environment.txt").read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    assert lines and all(re.fullmatch(r"[A-Za-z0-9_.\-\[\]]+==[0-9][0-9A-Za-z.\-+]*", ln) for ln in lines), lines
    for needed in ("numpy", "sympy", "matplotlib", "ipywidgets", "ipympl", "jupyterlab", "nbval",
                   "nbconvert", "pytest", "hypothesis", "jupyterlab-slideshow"):
        assert any(ln.lower().startswith(needed + "==") for ln in lines), needed


def test_every_notebook_is_listed_in_the_readme():
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        assert f"notebooks/{nb.name}" in README, nb.name


def test_no_star_imports_and_typed_public_api():
    for path in (ROOT / "ikcourse").rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert all(a.name != "*" for a in node.names), f"star import in {path}"
            if isinstance(node, ast.FunctionDef) and not node.name.startswith("_") and node.col_offset == 0:
                assert node.returns is not None, f"{path.name}:{node.name} has no return type hint"
                assert ast.get_docstring(node), f"{path.name}:{node.name} has no docstring"


def test_importing_the_package_does_nothing():
    code = ("import matplotlib, sys; before = dict(matplotlib.rcParams); "
            "import ikcourse, ikcourse.arm, ikcourse.symbolic, ikcourse.landscape, ikcourse.plotting, "
            "ikcourse.widgets, ikcourse.exercises; "
            "import pkgutil, importlib; [importlib.import_module(m.name) for m in "
            "pkgutil.walk_packages(ikcourse.__path__, 'ikcourse.')]; "
            "assert dict(matplotlib.rcParams) == before, 'rcParams changed'")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""


def test_every_pin_has_wheels_for_each_supported_python_and_platform():
    """tools/wheels.py resolved environment.txt from wheels only, for Python 3.11-3.14 on Windows,
    macOS (arm64, x86_64) and Linux; its report must be of the current pins (it takes minutes,
    so it is stored: after changing a pin run `python tools/wheels.py --write`)."""
    import wheels
    report = (ROOT / "tools" / "wheels-report.txt").read_text().splitlines()
    assert report[0].endswith(wheels.requirements_hash()), (
        "environment.txt changed since tools/wheels-report.txt was written: run python tools/wheels.py --write")
    rows = [ln for ln in report[1:-1]]
    assert len(rows) == len(wheels.PYTHONS) * len(wheels.PLATFORMS)
    assert all(ln.startswith("ok ") for ln in rows), [ln for ln in rows if not ln.startswith("ok ")]
    import course
    assert {tuple(map(int, py.split("."))) for py in wheels.PYTHONS} == set(course.SUPPORTED)


def test_nothing_a_user_runs_needs_bash():
    """tools/ and benchmarks/ call no shell scripts and no GNU tools (only .ci/run, CI's, is bash)."""
    for path in [*(ROOT / "tools").glob("*.py"), *(ROOT / "benchmarks").glob("*.py")]:
        text = path.read_text()
        for bad in ('"bash"', "'bash'", "sha256sum", "shell=True", '"sed"', '"cut"'):
            assert bad not in text, f"{path.name} uses {bad}"
    assert (ROOT / "tools" / "course").read_text().count("\n") <= 3     # the alias only forwards
