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
