"""Singularities: how close a Jacobian is to losing rank, and what to do about it.

Everything here works on a batch of matrices ``J`` of shape ``(..., m, n)`` (one call for
a whole grid of configurations) and is built on the singular values
``σ1 >= σ2 >= .. >= σk >= 0`` (``k = min(m, n)``) that :func:`singular_values` returns.

The convention for "singular" (used by every function of this module)
--------------------------------------------------------------------
A matrix counts as **singular (rank-deficient) when its smallest singular value is at most
``max(atol, rcond · σ1)``**, with ``rcond = RANK_RCOND = 1e-8`` and ``atol = 0`` by default.
The test is *relative*, so it does not depend on units (metres or millimetres give the same
verdict); a zero matrix is singular. Why 1e-8 ≈ √ε: the normal-equation formulas of the
left/right inverse invert ``AᵀA`` or ``AAᵀ``, whose condition number is ``cond(A)²``; below
σ_min/σ_max = 1e-8 that exceeds 1e16 = 1/ε and the formulas can have no correct digit left
(the SVD pseudoinverse loses only ``log10 cond(A)`` digits). A matrix that passes the test can
still be badly *ill-conditioned*: use :func:`condition_number` to see how close to singular it is.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0])
>>> J = arm.jacobian([[0.3, 0.0], [0.3, np.pi / 2]])     # straight arm, then elbow at 90°
>>> manipulability(J).round(6).tolist()                   # L1 L2 |sin θ2|
[0.0, 2.0]
>>> is_singular(J).tolist()
[True, False]
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.tolerances import RANK_RCOND


def _matrices(A: ArrayLike, name: str) -> np.ndarray:
    """``A`` as a finite float array of matrices, shape (..., m, n) with m, n >= 1."""
    arr = as_float_array(A, name, ndim_min=2)
    if arr.shape[-1] == 0 or arr.shape[-2] == 0:
        raise ValueError(f"{name} must be a (..., m, n) array of matrices with m, n >= 1, got shape {arr.shape}")
    return arr


def _tolerances(rcond: float, atol: float) -> tuple[float, float]:
    return positive_float(rcond, "rcond", allow_zero=True), positive_float(atol, "atol", allow_zero=True)


def singular_values(J: ArrayLike) -> np.ndarray:
    """The singular values of every matrix in a batch, largest first.

    Parameters
    ----------
    J : array_like, shape (..., m, n)

    Returns
    -------
    numpy.ndarray, shape (..., min(m, n))
        ``σ1 >= σ2 >= ..`` (all >= 0): the semi-axes of the velocity ellipse. Matrices with two
        rows or two columns (every planar position Jacobian) use a closed form as accurate as
        LAPACK's SVD and several times faster on a grid; others use ``np.linalg.svd``.

    Examples
    --------
    >>> singular_values([[3.0, 0.0], [0.0, -4.0]]).tolist()
    [4.0, 3.0]
    >>> singular_values(np.zeros((5, 2, 3))).shape
    (5, 2)
    """
    J = _matrices(J, "J")
    m, n = J.shape[-2:]
    if min(m, n) == 2 and max(m, n) <= 16:
        return _singular_values_two_rows(J if m == 2 else np.swapaxes(J, -1, -2))
    return np.linalg.svd(J, compute_uv=False)


def _singular_values_two_rows(J: np.ndarray) -> np.ndarray:
    """σ1 >= σ2 of (..., 2, n) matrices in closed form, ~10x faster than a batched LAPACK SVD.

    With ``J Jᵀ = [[p, r], [r, t]]``, the larger eigenvalue ``σ1² = (p + t + hypot(p − t, 2r)) / 2`` is a
    sum of non-negative terms (accurate also when σ1 ≈ σ2), and ``σ1 σ2 = √det(J Jᵀ)`` comes from the
    2 x 2 minors (Cauchy-Binet: ``det(J Jᵀ) = Σ_{i<j} minor_ij²``), so ``σ2 = σ1 σ2 / σ1`` stays
    accurate near a singularity (no cancellation).
    """
    # scaled by the largest entry, so the squares below neither overflow (|J| ~ 1e+80) nor
    # underflow (|J| ~ 1e-80); the singular values scale back linearly
    c = np.max(np.abs(J), axis=(-2, -1))
    c = np.where(c > 0, c, 1.0)
    J = J / c[..., None, None]
    a, b = J[..., 0, :], J[..., 1, :]
    minors = a[..., :, None] * b[..., None, :] - a[..., None, :] * b[..., :, None]
    w = np.sqrt(0.5 * np.sum(minors ** 2, axis=(-2, -1)))          # σ1 σ2
    p, t, r = np.sum(a * a, axis=-1), np.sum(b * b, axis=-1), np.sum(a * b, axis=-1)
    s1 = np.sqrt(0.5 * (p + t + np.hypot(p - t, 2 * r)))
    s2 = np.where(s1 > 0, w / np.where(s1 > 0, s1, 1.0), 0.0)
    return np.stack([s1, np.minimum(s2, s1)], axis=-1) * c[..., None]


def smallest_singular_value(J: ArrayLike) -> np.ndarray:
    """σ_min of every matrix: the distance (in the 2-norm) to the nearest rank-deficient matrix.

    Parameters
    ----------
    J : array_like, shape (..., m, n)

    Returns
    -------
    numpy.ndarray, shape (...)
        For a 2 x n position Jacobian: the slowest tip speed in the worst direction per
        1 rad/s of joint motion. Zero exactly at a singularity.

    Examples
    --------
    >>> float(smallest_singular_value([[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]))   # a row of zeros
    0.0
    """
    return singular_values(J)[..., -1]


def manipulability(J: ArrayLike) -> np.ndarray:
    """Yoshikawa's manipulability ``w = √det(J Jᵀ)``, computed as the product of the singular values.

    Parameters
    ----------
    J : array_like, shape (..., m, n)
        With ``m <= n`` (a square or redundant arm), ``w = √det(J Jᵀ) = σ1 ·· σm``; for a square
        ``J`` that is ``|det J|``. For ``m > n`` the matrix ``J Jᵀ`` is always singular and the
        product ``σ1 ·· σn = √det(Jᵀ J)`` is returned instead.

    Returns
    -------
    numpy.ndarray, shape (...)
        ``w >= 0``; proportional to the area (volume) of the velocity ellipse; 0 exactly at
        a singularity. Using singular values avoids the negative round-off that
        ``sqrt(det(J @ J.T))`` can produce at a singularity.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> J = PlanarArm([2.0, 1.0, 1.0]).jacobian([0.0, np.pi / 2, 0.0])   # the lecture's Example 2
    >>> round(float(manipulability(J)) ** 2, 9)                          # det(J Jᵀ)
    20.0
    """
    return np.prod(singular_values(J), axis=-1)


def condition_number(J: ArrayLike) -> np.ndarray:
    """The 2-norm condition number ``σ_max / σ_min`` of every matrix (``inf`` when σ_min = 0).

    Parameters
    ----------
    J : array_like, shape (..., m, n)

    Returns
    -------
    numpy.ndarray, shape (...)
        ``>= 1``; 1 when the velocity ellipse is a circle (isotropic), ``inf`` at an exact
        singularity. Roughly: solving ``J x = b`` loses ``log10(cond)`` decimal digits.

    Examples
    --------
    >>> condition_number([[[2.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, 0.0]]]).tolist()
    [2.0, inf]
    """
    s = singular_values(J)
    big, small = s[..., 0], s[..., -1]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(small > 0, big / np.where(small > 0, small, 1.0), np.inf)


def numerical_rank(J: ArrayLike, *, rcond: float = RANK_RCOND, atol: float = 0.0) -> np.ndarray:
    """The number of singular values above ``max(atol, rcond · σ_max)`` (the module's convention).

    Parameters
    ----------
    J : array_like, shape (..., m, n)
    rcond, atol : float
        Relative and absolute tolerance, both >= 0.

    Returns
    -------
    numpy.ndarray of int, shape (...)

    Examples
    --------
    >>> numerical_rank([[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]).tolist()   # the lecture's Example 1
    1
    """
    rcond, atol = _tolerances(rcond, atol)
    s = singular_values(J)
    tol = np.maximum(atol, rcond * s[..., :1])
    return np.sum(s > tol, axis=-1)


def is_singular(J: ArrayLike, *, rcond: float = RANK_RCOND, atol: float = 0.0) -> np.ndarray:
    """True where ``J`` has less than full rank ``min(m, n)``: ``σ_min <= max(atol, rcond · σ_max)``.

    Parameters
    ----------
    J : array_like, shape (..., m, n)
    rcond : float
        Relative tolerance (default :data:`RANK_RCOND` = 1e-8), >= 0.
    atol : float
        Absolute tolerance in the units of ``J`` (default 0), >= 0.

    Returns
    -------
    numpy.ndarray of bool, shape (...)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0])
    >>> is_singular(arm.jacobian([[0.0, np.pi], [0.0, 1e-3]])).tolist()   # folded; nearly straight
    [True, False]
    >>> bool(is_singular(arm.jacobian([0.0, 1e-3]), atol=1e-2))          # an absolute tolerance
    True
    """
    rcond, atol = _tolerances(rcond, atol)
    s = singular_values(J)
    return s[..., -1] <= np.maximum(atol, rcond * s[..., 0])


class VelocityEllipse(NamedTuple):
    """The velocity ellipse(oid) ``{J θ̇ : ‖θ̇‖ <= 1}`` of a Jacobian ``J`` (m x n).

    Attributes
    ----------
    axes : numpy.ndarray, shape (..., m)
        Semi-axis lengths, largest first: the singular values, padded with zeros when ``m > n``.
    directions : numpy.ndarray, shape (..., m, m)
        Column ``i`` is the unit direction of semi-axis ``i`` (a left singular vector).
    """

    axes: np.ndarray
    directions: np.ndarray


def velocity_ellipse(J: ArrayLike) -> VelocityEllipse:
    """Semi-axes and their directions of the image of the unit ball of joint rates.

    Tip velocities ``ẋ = J θ̇`` with ``‖θ̇‖ <= 1`` fill an ellipse (ellipsoid for m = 3) whose
    semi-axes are ``σi ui`` (``J = U Σ Vᵀ``). At a singularity a semi-axis is 0: the ellipse
    collapses to a line and the tip cannot move along ``u_m`` at all.

    Parameters
    ----------
    J : array_like, shape (..., m, n)

    Returns
    -------
    VelocityEllipse
        ``axes`` (..., m) and ``directions`` (..., m, m).

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> e = velocity_ellipse(PlanarArm([1.0, 1.0]).jacobian([0.0, 0.0]))   # straight along x
    >>> e.axes.round(6).tolist()                       # a line: the tip moves only along y
    [2.236068, 0.0]
    >>> np.abs(e.directions[:, 0]).round(6).tolist()
    [0.0, 1.0]
    """
    J = _matrices(J, "J")
    m, n = J.shape[-2:]
    U, s, _ = np.linalg.svd(J, full_matrices=True)
    if m > n:
        s = np.concatenate([s, np.zeros(s.shape[:-1] + (m - n,))], axis=-1)
    return VelocityEllipse(s, U)


def ellipse_points(J: ArrayLike, center: ArrayLike = (0.0, 0.0), *, scale: float = 1.0,
                   num: int = 73) -> np.ndarray:
    """Points on the velocity ellipse of a 2 x n Jacobian, ready to plot.

    Parameters
    ----------
    J : array_like, shape (..., 2, n)
    center : array_like, shape (..., 2)
        Where to draw each ellipse (usually the tip); broadcasts against ``J``'s leading axes.
    scale : float
        Multiplies the semi-axes (> 0): ``scale = 0.2`` draws the tip displacement in 0.2 s.
    num : int
        Points per ellipse (>= 3); the first and last coincide, so the curve is closed.

    Returns
    -------
    numpy.ndarray, shape (..., num, 2)
        ``center + scale · J θ̇`` for unit joint-rate vectors ``θ̇`` that map onto the boundary.

    Examples
    --------
    >>> pts = ellipse_points([[2.0, 0.0], [0.0, 1.0]], num=5)
    >>> pts.round(6).tolist()
    [[2.0, 0.0], [0.0, 1.0], [-2.0, 0.0], [-0.0, -1.0], [2.0, -0.0]]
    """
    J = _matrices(J, "J")
    if J.shape[-2] != 2:
        raise ValueError(f"J must have 2 rows (a position Jacobian) to draw an ellipse, got shape {J.shape}")
    center = as_float_array(center, "center", last_dim=2)
    scale = positive_float(scale, "scale")
    num = positive_int(num, "num", minimum=3)
    e = velocity_ellipse(J)
    t = np.linspace(0.0, 2 * np.pi, num)
    circle = np.stack([np.cos(t), np.sin(t)], axis=-1)                  # (num, 2)
    offsets = np.einsum("...ij,...j,tj->...ti", e.directions, e.axes, circle)
    return center[..., None, :] + scale * offsets


# ---------------------------------------------------------------------------- inverses
def _ratio_text(ratio: float) -> str:
    """σ_min/σ_max for a message: round-off-sized ratios as a bound, so messages are reproducible."""
    return "< 1e-14" if ratio < 1e-14 else f"= {ratio:.1e}"


def _require_full_rank(A: np.ndarray, rcond: float, formula: str) -> None:
    s = np.linalg.svd(A, compute_uv=False)
    bad = s[..., -1] <= rcond * s[..., 0]
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(np.atleast_1d(bad))[0]) if A.ndim > 2 else ()
        s_bad = s[idx] if A.ndim > 2 else s
        ratio = s_bad[-1] / s_bad[0] if s_bad[0] > 0 else 0.0
        where = f" (matrix {idx} of the batch, {int(np.sum(bad))} rank-deficient in all)" if idx else ""
        rank = int(np.sum(s_bad > rcond * s_bad[0]))
        raise ValueError(
            f"A is rank-deficient{where}: rank {rank} < {min(A.shape[-2:])} "
            f"(σ_min/σ_max {_ratio_text(ratio)}, at most rcond = {rcond:g}), so {formula} does not exist; "
            "use the SVD pseudoinverse (pseudoinverse, np.linalg.pinv) or damped least squares")


def left_inverse(A: ArrayLike, *, rcond: float = RANK_RCOND) -> np.ndarray:
    """The lecture's left inverse ``A⁺ = (AᵀA)⁻¹Aᵀ`` of a tall matrix (m >= n, full column rank).

    It satisfies ``A⁺ A = I_n`` and equals the Moore-Penrose pseudoinverse; ``A⁺ b`` is the
    least-squares solution of ``A x = b``.

    Parameters
    ----------
    A : array_like, shape (..., m, n) with m >= n
    rcond : float
        The module's singularity tolerance: ``A`` must have ``σ_min > rcond · σ_max``.

    Returns
    -------
    numpy.ndarray, shape (..., n, m)

    Raises
    ------
    ValueError
        When ``m < n`` (use :func:`right_inverse`) or ``A`` is rank-deficient (``AᵀA`` is
        singular): never a raw ``LinAlgError``.

    Examples
    --------
    >>> A = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    >>> left_inverse(A).round(4).tolist()
    [[0.6667, -0.3333, 0.3333], [-0.3333, 0.6667, 0.3333]]
    >>> left_inverse([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: A is rank-deficient: rank 1 < 2 (σ_min/σ_max ..., at most rcond = 1e-08), so the left inverse (AᵀA)⁻¹Aᵀ does not exist; use the SVD pseudoinverse (pseudoinverse, np.linalg.pinv) or damped least squares
    """
    A = _matrices(A, "A")
    rcond = positive_float(rcond, "rcond", allow_zero=True)
    m, n = A.shape[-2:]
    if m < n:
        raise ValueError(f"A must be tall (m >= n) for a left inverse, got shape {A.shape} "
                         "with m < n: use right_inverse")
    _require_full_rank(A, rcond, "the left inverse (AᵀA)⁻¹Aᵀ")
    At = np.swapaxes(A, -1, -2)
    try:
        return np.linalg.solve(At @ A, At)
    except np.linalg.LinAlgError as exc:  # pragma: no cover - excluded by the rank test above
        raise ValueError(f"A is rank-deficient, AᵀA cannot be inverted: {exc}") from exc


def right_inverse(A: ArrayLike, *, rcond: float = RANK_RCOND) -> np.ndarray:
    """The lecture's right inverse ``A⁺ = Aᵀ(AAᵀ)⁻¹`` of a wide matrix (m <= n, full row rank).

    It satisfies ``A A⁺ = I_m`` and equals the Moore-Penrose pseudoinverse; ``A⁺ b`` is the
    solution of ``A x = b`` of smallest norm (for a redundant arm: the smallest joint rates
    that give the tip velocity ``b``).

    Parameters
    ----------
    A : array_like, shape (..., m, n) with m <= n
    rcond : float
        The module's singularity tolerance: ``A`` must have ``σ_min > rcond · σ_max``.

    Returns
    -------
    numpy.ndarray, shape (..., n, m)

    Raises
    ------
    ValueError
        When ``m > n`` (use :func:`left_inverse`) or ``A`` is rank-deficient (``AAᵀ`` is
        singular): never a raw ``LinAlgError``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> J = PlanarArm([2.0, 1.0, 1.0]).jacobian([0.0, np.pi / 2, 0.0])   # 2 x 3
    >>> bool(np.allclose(J @ right_inverse(J), np.eye(2)))
    True
    >>> right_inverse(PlanarArm([2.0, 1.0, 1.0]).jacobian([0.0, 0.0, 0.0]))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: A is rank-deficient: rank 1 < 2 (σ_min/σ_max ..., at most rcond = 1e-08), so the right inverse Aᵀ(AAᵀ)⁻¹ does not exist; use the SVD pseudoinverse (pseudoinverse, np.linalg.pinv) or damped least squares
    """
    A = _matrices(A, "A")
    rcond = positive_float(rcond, "rcond", allow_zero=True)
    m, n = A.shape[-2:]
    if m > n:
        raise ValueError(f"A must be wide (m <= n) for a right inverse, got shape {A.shape} "
                         "with m > n: use left_inverse")
    _require_full_rank(A, rcond, "the right inverse Aᵀ(AAᵀ)⁻¹")
    At = np.swapaxes(A, -1, -2)
    try:
        # A⁺ = Aᵀ (AAᵀ)⁻¹  <=>  (A⁺)ᵀ = (AAᵀ)⁻¹ A  (AAᵀ is symmetric)
        return np.swapaxes(np.linalg.solve(A @ At, A), -1, -2)
    except np.linalg.LinAlgError as exc:  # pragma: no cover - excluded by the rank test above
        raise ValueError(f"A is rank-deficient, AAᵀ cannot be inverted: {exc}") from exc


def pseudoinverse(A: ArrayLike, *, rcond: float = RANK_RCOND) -> np.ndarray:
    """The Moore-Penrose pseudoinverse from the SVD, ``A⁺ = V Σ⁺ Uᵀ``: exists for every matrix.

    Singular values ``σi <= rcond · σ_max`` are treated as zero (their ``1/σi`` is replaced by 0),
    so unlike :func:`left_inverse` / :func:`right_inverse` this never fails at a singularity.
    Same result as ``np.linalg.pinv(A, rtol=rcond)``, written out to show how it works.

    Parameters
    ----------
    A : array_like, shape (..., m, n)
    rcond : float
        Relative cut-off, >= 0 (the module's convention).

    Returns
    -------
    numpy.ndarray, shape (..., n, m)

    Examples
    --------
    >>> pseudoinverse([[1.0, 2.0], [2.0, 4.0]]).round(4).tolist()     # singular: no inverse, but A⁺
    [[0.04, 0.08], [0.08, 0.16]]
    """
    A = _matrices(A, "A")
    rcond = positive_float(rcond, "rcond", allow_zero=True)
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > rcond * s[..., :1]
    s_inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    return np.swapaxes(Vt, -1, -2) @ (s_inv[..., :, None] * np.swapaxes(U, -1, -2))
