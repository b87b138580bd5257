"""How small joint-angle errors move the tip: linear prediction, covariance, ellipses, Monte Carlo.

To first order an error ``δθ`` in the joint angles moves the tip by ``δx ≈ J(θ) δθ``
(:func:`linear_tip_error`); the exact change is ``FK(θ + δθ) − FK(θ)``
(:func:`exact_tip_error`), and the gap between the two is the Taylor remainder, of order
``|δθ|²`` (:func:`linearization_error`). Random encoder errors with covariance ``Σ`` give
tip errors with covariance ``J Σ Jᵀ`` to first order (:func:`tip_covariance`), drawn as an
error ellipse (:func:`ellipse_axes`, :func:`ellipse_points`) and checked against a seeded
Monte-Carlo cloud (:func:`monte_carlo`).

Joint errors ``sigma`` are given in one of three forms: a number (the same standard
deviation σ for every joint), a vector ``(n,)`` of standard deviations, or a full ``(n, n)``
covariance matrix. Everything is in radians and broadcasts over leading axes of ``q``.

Examples
--------
The lecture's Example 1: home position, θ2 off by 0.1 rad, L = (2, 1, 1):

>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> linear_tip_error(arm, [0.0, 0.0, 0.0], [0.0, 0.1, 0.0]).round(6).tolist()
[0.0, 0.2]
>>> exact_tip_error(arm, [0.0, 0.0, 0.0], [0.0, 0.1, 0.0]).round(6).tolist()
[-0.009992, 0.199667]
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.arm import TASKS, PlanarArm, wrap_angle


def _check_arm(arm) -> PlanarArm:
    if not isinstance(arm, PlanarArm):
        raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
    return arm


def _q_dq(arm: PlanarArm, q, dq) -> tuple[np.ndarray, np.ndarray]:
    arm = _check_arm(arm)
    return as_float_array(q, "q", last_dim=arm.n), as_float_array(dq, "dq", last_dim=arm.n)


def linear_tip_error(arm: PlanarArm, q: ArrayLike, dq: ArrayLike, task: str = "position") -> np.ndarray:
    """The first-order prediction ``δx = J(θ) δθ`` of the tip error.

    Parameters
    ----------
    arm : PlanarArm
    q : array_like, shape (..., n)
        The nominal joint angles (radians).
    dq : array_like, shape (..., n)
        The joint errors (radians); broadcasts against ``q``.
    task : {"position", "pose"}

    Returns
    -------
    numpy.ndarray, shape (..., 2) or (..., 3)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> linear_tip_error(arm, [0.0, np.pi / 2, 0.0], [0.0, 0.1, 0.0]).round(6).tolist()   # Example 2
    [-0.2, 0.0]
    """
    q, dq = _q_dq(arm, q, dq)
    choice(task, "task", TASKS)
    return np.einsum("...ij,...j->...i", arm.jacobian(q, task), dq)


def exact_tip_error(arm: PlanarArm, q: ArrayLike, dq: ArrayLike, task: str = "position") -> np.ndarray:
    """The exact change of the tip ``FK(θ + δθ) − FK(θ)`` (for the pose, the angle change wrapped).

    Parameters
    ----------
    arm : PlanarArm
    q, dq : array_like, shape (..., n)
    task : {"position", "pose"}

    Returns
    -------
    numpy.ndarray, shape (..., 2) or (..., 3)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> exact_tip_error(arm, [0.0, np.pi / 2, 0.0], [0.0, 0.1, 0.0]).round(6).tolist()   # Example 2
    [-0.199667, -0.009992]
    """
    q, dq = _q_dq(arm, q, dq)
    choice(task, "task", TASKS)
    if task == "position":
        return arm.fk(q + dq) - arm.fk(q)
    d = arm.pose(q + dq) - arm.pose(q)
    return np.concatenate([d[..., :2], wrap_angle(d[..., 2:])], axis=-1)


def linearization_error(arm: PlanarArm, q: ArrayLike, dq: ArrayLike) -> np.ndarray:
    """``‖(FK(θ + δθ) − FK(θ)) − J δθ‖``: how far the linear prediction is from the exact change.

    By Taylor's theorem this is ``½ |δθᵀ H δθ| + O(|δθ|³)`` (H the second derivatives of
    FK), so it falls like ``|δθ|²``: a slope of 2 on log-log axes.

    Returns
    -------
    numpy.ndarray, shape (...)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([1.0])
    >>> [round(float(linearization_error(arm, [0.0], [d])) / d**2, 4) for d in (1e-1, 1e-2, 1e-3)]
    [0.4999, 0.5, 0.5]
    """
    gap = exact_tip_error(arm, q, dq) - linear_tip_error(arm, q, dq)
    return np.linalg.norm(gap, axis=-1)


def joint_covariance(sigma: ArrayLike, n: int) -> np.ndarray:
    """The joint-error covariance ``Σ`` from a std (number), stds ``(n,)`` or a covariance ``(n, n)``.

    Raises ``ValueError`` naming ``sigma`` for negative or non-finite values, a wrong
    shape, or a matrix that is not symmetric positive semi-definite.

    Examples
    --------
    >>> joint_covariance(0.1, 2).round(6).tolist()
    [[0.01, 0.0], [0.0, 0.01]]
    >>> joint_covariance([0.1, 0.2], 2).round(6).tolist()
    [[0.01, 0.0], [0.0, 0.04]]
    """
    n = positive_int(n, "n")
    s = as_float_array(sigma, "sigma")
    if s.ndim == 0 or s.shape == (n,):
        if np.any(s < 0):
            raise ValueError(f"sigma (standard deviations) must be >= 0, got {sigma!r}")
        return np.diag(np.broadcast_to(s, (n,)) ** 2)
    if s.shape != (n, n):
        raise ValueError(f"sigma must be a number, shape ({n},) stds or a ({n}, {n}) covariance, "
                         f"got shape {s.shape}")
    scale = max(float(np.abs(s).max()), 1e-300)
    if not np.allclose(s, s.T, rtol=0, atol=1e-12 * scale):
        raise ValueError("sigma as a covariance matrix must be symmetric")
    if np.linalg.eigvalsh(s).min() < -1e-12 * scale:
        raise ValueError("sigma as a covariance matrix must be positive semi-definite")
    return (s + s.T) / 2


def tip_covariance(arm: PlanarArm, q: ArrayLike, sigma: ArrayLike) -> np.ndarray:
    """The first-order covariance of the tip position, ``J Σ Jᵀ``.

    Parameters
    ----------
    arm : PlanarArm
    q : array_like, shape (..., n)
    sigma : float, array_like (n,) or (n, n)
        Joint-error standard deviation(s) in radians, or their covariance matrix.

    Returns
    -------
    numpy.ndarray, shape (..., 2, 2)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> (tip_covariance(arm, [0.0, 0.0, 0.0], 0.01) * 1e4).round(6).tolist()   # home: no x spread
    [[0.0, 0.0], [0.0, 21.0]]
    """
    arm = _check_arm(arm)
    q = as_float_array(q, "q", last_dim=arm.n)
    cov = joint_covariance(sigma, arm.n)
    J = arm.jacobian(q)
    return J @ cov @ np.swapaxes(J, -1, -2)


class Ellipse(NamedTuple):
    """An error ellipse ``{c + k (a cos t u + b sin t v)}``: semi-axes along the principal directions.

    Attributes
    ----------
    semi_axes : numpy.ndarray, shape (..., 2)
        ``(major, minor)`` semi-axis lengths, ``k`` standard deviations each (major >= minor >= 0).
    angle : numpy.ndarray, shape (...)
        Direction of the major axis, radians in (−π/2, π/2].
    """

    semi_axes: np.ndarray
    angle: np.ndarray

    @property
    def aspect(self) -> np.ndarray:
        """``minor / major`` (0 for a degenerate, segment-like ellipse; 1 for a circle)."""
        major, minor = self.semi_axes[..., 0], self.semi_axes[..., 1]
        return np.divide(minor, major, out=np.zeros_like(major), where=major > 0)


def _check_cov2(cov) -> np.ndarray:
    cov = as_float_array(cov, "cov", ndim_min=2)
    if cov.shape[-2:] != (2, 2):
        raise ValueError(f"cov must have shape (..., 2, 2), got {cov.shape}")
    return cov


def ellipse_axes(cov: ArrayLike, k: float = 1.0) -> Ellipse:
    """Semi-axes and orientation of the ``k``-σ ellipse of a 2 × 2 covariance.

    The semi-axes are ``k √λ`` for the eigenvalues λ of ``cov`` (tiny negative rounding
    errors clipped to 0), so a rank-1 covariance — the arm at a singularity — gives a
    minor axis of 0: the ellipse degenerates to a segment.

    Parameters
    ----------
    cov : array_like, shape (..., 2, 2)
        Symmetric covariance matrices.
    k : float
        Scale in standard deviations (> 0). A 2-D Gaussian falls inside the k-σ ellipse
        with probability ``1 − exp(−k²/2)`` (:func:`coverage`).

    Returns
    -------
    Ellipse

    Examples
    --------
    >>> e = ellipse_axes([[4.0, 0.0], [0.0, 1.0]])
    >>> e.semi_axes.tolist(), float(e.angle)
    ([2.0, 1.0], 0.0)
    >>> ellipse_axes([[1.0, 1.0], [1.0, 1.0]]).semi_axes.round(6).tolist()   # rank 1: a segment
    [1.414214, 0.0]
    """
    cov = _check_cov2(cov)
    k = positive_float(k, "k")
    cov = (cov + np.swapaxes(cov, -1, -2)) / 2
    vals, vecs = np.linalg.eigh(cov)                       # ascending
    vals = np.clip(vals[..., ::-1], 0.0, None)
    major = vecs[..., :, 1]
    angle = np.arctan2(major[..., 1], major[..., 0])
    angle = np.where(angle > np.pi / 2, angle - np.pi, angle)
    angle = np.where(angle <= -np.pi / 2, angle + np.pi, angle)
    return Ellipse(k * np.sqrt(vals), angle)


def ellipse_points(center: ArrayLike, cov: ArrayLike, k: float = 1.0, num: int = 100) -> np.ndarray:
    """Points on the ``k``-σ ellipse of ``cov`` around ``center``, for drawing (closed polyline).

    Parameters
    ----------
    center : array_like, shape (..., 2)
    cov : array_like, shape (..., 2, 2)
    k : float
    num : int
        Number of points; the first and last coincide.

    Returns
    -------
    numpy.ndarray, shape (..., num, 2)

    Examples
    --------
    >>> pts = ellipse_points([1.0, 0.0], [[4.0, 0.0], [0.0, 1.0]], num=5)
    >>> pts.round(6).tolist()
    [[3.0, 0.0], [1.0, 1.0], [-1.0, 0.0], [1.0, -1.0], [3.0, -0.0]]
    """
    center = as_float_array(center, "center", last_dim=2)
    e = ellipse_axes(cov, k)
    num = positive_int(num, "num", minimum=3)
    t = np.linspace(0.0, 2 * np.pi, num)
    a, b = e.semi_axes[..., 0, None], e.semi_axes[..., 1, None]
    c, s = np.cos(e.angle)[..., None], np.sin(e.angle)[..., None]
    u, v = a * np.cos(t), b * np.sin(t)                    # (..., num) in the principal frame
    pts = np.stack([c * u - s * v, s * u + c * v], axis=-1)
    return center[..., None, :] + pts


def coverage(k: float) -> float:
    """The probability that a 2-D Gaussian sample falls inside its ``k``-σ ellipse, ``1 − e^(−k²/2)``.

    Examples
    --------
    >>> round(coverage(1.0), 4), round(coverage(2.0), 4)
    (0.3935, 0.8647)
    """
    k = positive_float(k, "k")
    return float(-np.expm1(-k * k / 2))


def mahalanobis_sq(points: ArrayLike, center: ArrayLike, cov: ArrayLike) -> np.ndarray:
    """Squared Mahalanobis distance ``dᵀ cov⁻¹ d`` of points from ``center``.

    A point is inside the k-σ ellipse when this is <= k². A singular covariance (the
    arm at a singularity) has no such distance: ``ValueError`` naming ``cov``.

    Parameters
    ----------
    points : array_like, shape (..., 2)
    center : array_like, shape (2,) or broadcastable to ``points``
    cov : array_like, shape (2, 2) or (..., 2, 2) broadcastable

    Returns
    -------
    numpy.ndarray, shape (...)

    Examples
    --------
    >>> mahalanobis_sq([[2.0, 0.0], [0.0, 1.0]], [0.0, 0.0], [[4.0, 0.0], [0.0, 1.0]]).tolist()
    [1.0, 1.0]
    """
    points = as_float_array(points, "points", last_dim=2)
    center = as_float_array(center, "center", last_dim=2)
    cov = _check_cov2(cov)
    vals = np.linalg.eigvalsh((cov + np.swapaxes(cov, -1, -2)) / 2)
    if np.any(vals[..., 0] <= 1e-12 * np.maximum(vals[..., 1], 1e-300)):
        raise ValueError("cov is singular (the arm is at a singularity): the ellipse is a segment and "
                         "has no Mahalanobis distance")
    d = points - center
    inv = np.linalg.inv(cov)
    return np.einsum("...i,...ij,...j->...", d, inv, d)


class Samples(NamedTuple):
    """A Monte-Carlo experiment of joint errors (see :func:`monte_carlo`).

    Attributes
    ----------
    dq : numpy.ndarray, shape (..., size, n)
        The joint errors drawn.
    tip : numpy.ndarray, shape (..., size, 2)
        The exact tips ``FK(θ + δθ)``.
    linear : numpy.ndarray, shape (..., size, 2)
        The linear predictions ``FK(θ) + J δθ``.
    """

    dq: np.ndarray
    tip: np.ndarray
    linear: np.ndarray


def monte_carlo(arm: PlanarArm, q: ArrayLike, sigma: ArrayLike, rng: np.random.Generator,
                size: int = 1000) -> Samples:
    """Draw ``size`` random joint errors ``δθ ~ N(0, Σ)`` and push them through FK.

    Parameters
    ----------
    arm : PlanarArm
    q : array_like, shape (..., n)
        Nominal configuration(s); every one gets its own ``size`` samples.
    sigma : float, array_like (n,) or (n, n)
        Joint-error standard deviation(s) (radians) or covariance.
    rng : numpy.random.Generator
        The source of randomness (pass ``np.random.default_rng(seed)``: nothing here is global).
    size : int
        Samples per configuration.

    Returns
    -------
    Samples

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> s = monte_carlo(arm, [0.3, 0.6, 0.9], 0.01, np.random.default_rng(0), size=20000)
    >>> s.tip.shape, s.dq.shape
    ((20000, 2), (20000, 3))
    >>> emp = np.cov(s.tip.T); lin = tip_covariance(arm, [0.3, 0.6, 0.9], 0.01)
    >>> bool(np.allclose(emp, lin, rtol=0.05, atol=1e-6))
    True
    """
    arm = _check_arm(arm)
    q = as_float_array(q, "q", last_dim=arm.n)
    cov = joint_covariance(sigma, arm.n)
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator (np.random.default_rng(seed)), got {rng!r}")
    size = positive_int(size, "size")
    vals, vecs = np.linalg.eigh(cov)
    factor = vecs * np.sqrt(np.clip(vals, 0.0, None))      # Σ = F Fᵀ, fine for a singular Σ too
    z = rng.standard_normal(q.shape[:-1] + (size, arm.n))
    dq = z @ factor.T
    qq = q[..., None, :]
    tip = arm.fk(qq + dq)
    linear = arm.fk(qq) + np.einsum("...ij,...sj->...si", arm.jacobian(q), dq)
    return Samples(dq, tip, linear)
