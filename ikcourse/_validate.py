"""Input validation shared by the whole package (private).

Every public function turns its array arguments into float arrays through
:func:`as_float_array`, so bad input always raises a ``ValueError`` that names
the argument, never a NumPy broadcasting error or a silent NaN.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def as_float_array(value, name: str, *, last_dim: int | tuple[int, ...] | None = None,
                   ndim_min: int = 0) -> np.ndarray:
    """Return ``value`` as a finite float array or raise ``ValueError`` naming it.

    Parameters
    ----------
    value : array_like
        The argument to check.
    name : str
        The argument's name, used in the error message.
    last_dim : int or tuple of int, optional
        Allowed sizes of the last axis.
    ndim_min : int
        Minimum number of dimensions.
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers, got {value!r}") from exc
    if raw.dtype.kind not in "iufO":   # bool, complex, strings, ...: not a real number
        raise ValueError(f"{name} must be an array of real numbers, got {value!r} (dtype {raw.dtype})")
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers, got {value!r}") from exc
    if arr.ndim < ndim_min:
        raise ValueError(f"{name} must have at least {ndim_min} dimension(s), got shape {arr.shape}")
    if last_dim is not None:
        allowed = (last_dim,) if isinstance(last_dim, int) else tuple(last_dim)
        if arr.ndim == 0 or arr.shape[-1] not in allowed:
            want = " or ".join(str(a) for a in allowed)
            raise ValueError(f"{name} must have last dimension {want}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf), got {value!r}")
    return arr


def positive_float(value, name: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite float > 0 (or >= 0) or raise ``ValueError`` naming it."""
    if type(value) is float:        # the usual case, without the (slow) abstract-class check
        v = value
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    else:
        v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}, got {value!r}")
    return v


def real_float(value, name: str) -> float:
    """Return ``value`` as a finite float (any sign) or raise ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def positive_int(value, name: str, *, minimum: int = 1) -> int:
    """Return ``value`` as an int >= ``minimum`` or raise ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def choice(value, name: str, options: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``options`` or raise ``ValueError`` naming it."""
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {', '.join(repr(o) for o in options)}; got {value!r}")
    return value
