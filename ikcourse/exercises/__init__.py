"""Self-checking exercises.

An exercise cell holds a placeholder, ``...`` (Python's ``Ellipsis``), that the student
replaces with an answer; the check in the next cell returns a :class:`CheckResult`
that says one of three things, and never raises (so the student copy of a notebook
runs top to bottom):

* ``not attempted yet`` while the placeholder is still there,
* ``correct`` when the answer has the property asked for,
* a specific hint otherwise.

Checks test properties (FK of the answer reaches the target, the expression equals the
derivative), not golden arrays. The generic checks live here; each notebook's own
checks live in ``ikcourse.exercises.nbNN``.

Examples
--------
>>> check_number(..., 2.0)
⏳ Not attempted yet: replace ... with your answer.
>>> check_number(2.0000001, 2.0)
✅ Correct.
>>> check_number(3.0, 2.0, hint="Add the two link lengths.")
❌ Not yet: 3 is off by 1. Add the two link lengths.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Literal

import numpy as np

if TYPE_CHECKING:  # sympy is imported by the one check that needs it (about 30 MB of kernel memory)
    import sympy as sp

Status = Literal["not attempted", "correct", "incorrect"]

_ICONS = {"not attempted": "⏳ Not attempted yet:", "correct": "✅ Correct.", "incorrect": "❌ Not yet:"}


@dataclass(frozen=True)
class CheckResult:
    """The verdict of an exercise check; shows as one line in a notebook.

    Attributes
    ----------
    status : {"not attempted", "correct", "incorrect"}
    message : str
        What to do next (a hint for a wrong answer, a remark for a right one).
    """

    status: Status
    message: str = ""

    @property
    def correct(self) -> bool:
        """True when the answer was right."""
        return self.status == "correct"

    def __bool__(self) -> bool:
        return self.correct

    def __repr__(self) -> str:
        head = _ICONS[self.status]
        return f"{head} {self.message}".rstrip() if self.message else head


NOT_ATTEMPTED = CheckResult("not attempted", "replace ... with your answer.")


def is_placeholder(answer: Any) -> bool:
    """True if ``answer`` is, or contains, the placeholder ``...``.

    Examples
    --------
    >>> is_placeholder(...), is_placeholder([1.0, ...]), is_placeholder([1.0, 2.0])
    (True, True, False)
    """
    if answer is Ellipsis:
        return True
    if isinstance(answer, (list, tuple)):
        return any(is_placeholder(a) for a in answer)
    if isinstance(answer, dict):
        return any(is_placeholder(a) for a in answer.values())
    if isinstance(answer, np.ndarray) and answer.dtype == object:
        return any(is_placeholder(a) for a in answer.ravel())
    return False


def run_check(answer: Any, checker: Callable[[Any], tuple[bool, str]]) -> CheckResult:
    """Apply ``checker`` to ``answer`` with the placeholder and error handling every check needs.

    ``checker(answer)`` returns ``(ok, message)``. Whatever goes wrong inside it (a
    wrong shape, a string where a number was expected) becomes an ``incorrect``
    verdict that says what could not be understood, never an exception.

    Examples
    --------
    >>> run_check("abc", lambda a: (float(a) > 0, "must be positive"))
    ❌ Not yet: could not read your answer ('abc'): could not convert string to float: 'abc'
    """
    if is_placeholder(answer):
        return NOT_ATTEMPTED
    try:
        ok, message = checker(answer)
    except Exception as exc:  # a student's answer may be anything: report, never raise
        return CheckResult("incorrect", f"could not read your answer ({answer!r}): {exc}")
    return CheckResult("correct" if ok else "incorrect", message)


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def as_vector(answer: Any, size: int, what: str = "your answer") -> np.ndarray:
    """``answer`` as a finite float vector of ``size`` entries, or a readable ``ValueError``."""
    arr = np.asarray(answer, dtype=float).reshape(-1)
    if arr.size != size:
        raise ValueError(f"{what} should have {size} numbers, it has {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} contains NaN or inf")
    return arr


def check_number(answer: Any, expected: float, *, tol: float = 1e-6, hint: str = "") -> CheckResult:
    """Check a single number against a value the library computes.

    ``tol`` is absolute. ``hint`` is added to the message of a wrong answer.
    """
    def checker(a):
        value = float(a)
        err = abs(value - expected)
        if err <= tol:
            return True, ""
        return False, f"{_fmt(value)} is off by {_fmt(err)}. {hint}".strip()
    return run_check(answer, checker)


def check_point(answer: Any, expected: Any, *, tol: float = 1e-3, hint: str = "",
                what: str = "your point") -> CheckResult:
    """Check a point (or any short vector) against a value the library computes."""
    expected = np.asarray(expected, dtype=float).reshape(-1)

    def checker(a):
        v = as_vector(a, expected.size, what)
        err = float(np.linalg.norm(v - expected))
        if err <= tol:
            return True, ""
        return False, (f"{what} {np.round(v, 4).tolist()} is {_fmt(err)} away from the right one. "
                       f"{hint}").strip()
    return run_check(answer, checker)


def check_reaches(arm, q: Any, target: Any, *, tol: float = 1e-3, hint: str = "") -> CheckResult:
    """Check that joint angles ``q`` (radians) put the tip of ``arm`` on ``target``.

    The property tested is ‖FK(q) − target‖ <= tol, so every correct configuration
    (either elbow branch, any multiple of 2π) is accepted.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> check_reaches(PlanarArm([1.0, 1.0]), [0.0, np.pi / 2], [1.0, 1.0])
    ✅ Correct. FK(q) = (1.0000, 1.0000), 0 from the target.
    """
    target = np.asarray(target, dtype=float).reshape(-1)

    def checker(a):
        v = as_vector(a, arm.n, "q")
        tip = arm.fk(v)
        err = float(np.linalg.norm(tip - target[:2]))
        where = f"FK(q) = ({tip[0]:.4f}, {tip[1]:.4f}), {_fmt(err) if err > 1e-12 else '0'} from the target."
        if err <= tol:
            return True, where
        return False, f"{where} Angles are in radians. {hint}".strip()
    return run_check(q, checker)


def check_expression(answer: Any, expected: sp.Expr, *, hint: str = "") -> CheckResult:
    """Check a sympy expression for mathematical equality with ``expected``.

    Equality is tested by ``simplify(answer − expected) == 0`` and, if simplify cannot
    decide, numerically at random points (seeded).
    """
    import sympy as sp

    def checker(a):
        expr = sp.sympify(a)
        diff = sp.simplify(sp.expand_trig(expr - expected))
        if diff == 0:
            return True, ""
        free = sorted(diff.free_symbols, key=str)
        rng = np.random.default_rng(0)
        f = sp.lambdify(free, diff, "numpy")
        vals = [f(*rng.uniform(0.3, 1.7, len(free))) for _ in range(20)]
        if np.allclose(np.asarray(vals, dtype=float), 0, atol=1e-9):
            return True, ""
        return False, f"{expr} is not equal to the expected expression. {hint}".strip()
    return run_check(answer, checker)
