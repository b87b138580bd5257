"""One meaning per symbol: notebook 01's notation table is the course's single source, and the
notebooks keep to it where that can be checked mechanically.

Checked: the reserved code names (``arm2`` is always L = (2, 1), ``arm3`` L = (2, 1, 1), ``unit``
L = (1, 1)); and patterns that would give a reserved symbol a second meaning (λ as an eigenvalue,
σ as the encoder noise, K as a gain, h as a finite-difference step, an un-indexed α outside the
lecture's triangle of notebook 02). Each rule is shown to fail on a planted cell.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))

#: Reserved variable names and the only arm each may name (link lengths).
RESERVED_ARMS = {"arm2": [2.0, 1.0], "arm3": [2.0, 1.0, 1.0], "unit": [1.0, 1.0]}

#: (rule name, regex on markdown/code text, notebooks where it is allowed, why it is wrong)
SYMBOL_RULES = [
    ("lambda as an eigenvalue", re.compile(r"eigenvalues?[^.\n]{0,40}\\lambda|\\det\(\\lambda I|\\lambda I - A"),
     set(), "λ is the damping of DLS; eigenvalues are μ"),
    ("sigma as the encoder noise", re.compile(r"standard deviation \$\\sigma|\\Sigma = \\sigma\^2"),
     set(), "σᵢ are singular values; the noise standard deviation is s"),
    ("K as a gain", re.compile(r"gain \$K\b|gain K\b|\bK\(\\?x_d"),
     set(), "K was the lecture's FK map; the feedback gain is k_p"),
    ("h as a finite-difference step", re.compile(r"difference[^.\n]{0,30}\$h\b|\bstep \$h = |^\s*h = 1e-\d", re.M),
     set(), "h is the Newton step; the finite-difference step is δ"),
    ("the target vector not bold", re.compile(r"\\mathrm\{FK\}\(\\theta\)\s*-\s*x_d(?![\w(])"),
     set(), "the target vector is bold x_d = (x_d, y_d); plain x_d is its first component"),
    ("alpha without an index", re.compile(r"\\alpha(?![_a-zA-Z])(?!\s*_)"),
     {"01", "02"}, "α (no index) is the lecture's elbow angle of notebook 02; α_i is the DH twist; step lengths are η"),
]

#: Symbols the notation table of notebook 01 must define (so it really is the single source).
TABLE_SYMBOLS = [r"\theta_1", r"L_1", r"\phi", r"\mathbf{x}_d", "$J$", r"F(\theta)", "$h_k$", r"\Delta\theta",
                 r"$\delta$", r"$\eta$", r"$\lambda$", r"\sigma_1", r"$s$, $\Sigma$", r"\kappa", r"$\mu$", r"$k_p$",
                 r"\alpha_i", r"\alpha, \beta, \gamma", "`arm2`", "`arm3`", "`unit`"]


def arm_assignments(source: str) -> list[tuple[str, list[float]]]:
    """``(name, lengths)`` for every ``name = PlanarArm([...])`` with literal lengths in ``source``."""
    found = []
    try:
        tree = ast.parse(source)
    except SyntaxError:           # IPython magics: nothing the notation test needs
        return found
    for node in ast.walk(tree):
        if (isinstance(node, ast.Assign) and isinstance(node.value, ast.Call)
                and getattr(node.value.func, "id", None) == "PlanarArm" and node.value.args):
            try:
                lengths = [float(v) for v in ast.literal_eval(node.value.args[0])]
            except (ValueError, TypeError, SyntaxError):
                continue
            for target in node.targets:
                if isinstance(target, ast.Name):
                    found.append((target.id, lengths))
    return found


def notation_problems(nb, number: str) -> list[str]:
    """Every mechanically detectable use of a reserved symbol or name for something else."""
    problems = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            for name, lengths in arm_assignments(cell.source):
                if name in RESERVED_ARMS and lengths != RESERVED_ARMS[name]:
                    problems.append(f"cell {i}: `{name}` is L = {tuple(RESERVED_ARMS[name])} in the course, "
                                    f"here L = {tuple(lengths)}")
        for rule, pattern, allowed, why in SYMBOL_RULES:
            if number in allowed:
                continue
            match = pattern.search(cell.source)
            if match:
                problems.append(f"cell {i}: {rule} ({match.group(0)!r}): {why}")
    return problems


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_keeps_to_the_notation_table(path):
    nb = nbformat.read(path, as_version=4)
    assert notation_problems(nb, path.name[:2]) == []


def test_notation_table_of_01_defines_every_reserved_symbol():
    nb = nbformat.read(ROOT / "notebooks" / "01_two_worlds.ipynb", as_version=4)
    table = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown" and "Notation" in c.source)
    missing = [s for s in TABLE_SYMBOLS if s not in table]
    assert missing == []


@pytest.mark.parametrize("planted, expected", [
    ("unit = PlanarArm([2.0, 1.0])", "`unit`"),
    ("arm2 = PlanarArm([1.0, 1.0])", "`arm2`"),
    (r"Here $\det(\lambda I - A) = 0$", "lambda as an eigenvalue"),
    (r"errors of standard deviation $\sigma$", "sigma as the encoder noise"),
    (r"with feedback gain $K = 5$", "K as a gain"),
    ("h = 1e-6\nv = (f(x + h) - f(x - h)) / (2 * h)", "h as a finite-difference step"),
    (r"central differences (step $h = 10^{-6}$)", "h as a finite-difference step"),
    (r"the step $\alpha J^T F$", "alpha without an index"),
    (r"$F(\theta) = \mathrm{FK}(\theta) - x_d$", "the target vector not bold"),
])
def test_the_notation_check_can_fail(planted, expected):
    nb = nbformat.v4.new_notebook()
    is_code = "PlanarArm" in planted or planted.startswith("h =")
    nb.cells = [nbformat.v4.new_code_cell(planted) if is_code else nbformat.v4.new_markdown_cell(planted)]
    problems = notation_problems(nb, "07")
    assert any(expected in p for p in problems), problems


def test_dh_twist_with_an_index_is_allowed():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(r"$\mathrm{Rot}_x(\alpha_i)$, $\alpha_2 = 0$")]
    assert notation_problems(nb, "09") == []
