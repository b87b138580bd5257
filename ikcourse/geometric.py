"""Closed-form (geometric) inverse kinematics of the 2-link arm, and of the 3-link arm with a tool angle.

The lecture's "geometric (graphical) method" in the triangle base–elbow–tip, with the
distance ``P = √(x² + y²)`` from the base to the target:

* law of cosines at the elbow: ``P² = L1² + L2² − 2 L1 L2 cos α``, and ``θ2 = π − α``;
* law of cosines at the base: ``L2² = L1² + P² − 2 L1 P cos β``;
* direction of the target ``γ = atan2(y, x)``, and ``θ1 = γ − β``.

The lecture prints ``γ = tan⁻¹(y/x)``, which is wrong by π when ``x < 0`` (quadrants II and
III) and undefined at ``x = 0``; :func:`lecture_two_link_ik` keeps that literal version only
to show the pitfall. :func:`two_link_ik` uses ``atan2`` and returns **both** branches:

* branch 0, the lecture's: ``θ2 = π − α ∈ [0, π]``, ``θ1 = γ − β`` — seen from the base
  looking at the target, the elbow is on the right (clockwise) side of the line;
* branch 1, its mirror image across the base–target line: ``θ2 = −(π − α) ∈ [−π, 0]``,
  ``θ1 = γ + β``.

θ1 is wrapped to (−π, π]. Edge cases, handled on purpose:

* **Boundary circles** (``P = L1 + L2`` or ``P = |L1 − L2|``): one configuration; the two
  branches coincide (on the inner circle they read ``θ2 = +π`` and ``−π``, the same
  physical angle).
* **Rounding just outside the annulus**: a target within ``tol · (L1 + L2)`` outside it
  counts as on the boundary; the cosines are clipped to [−1, 1], so no NaN is ever returned.
* **Unreachable targets** raise :class:`UnreachableError` (a ``ValueError``) giving the
  distance and the reach; :func:`reachability` reports a batch without raising, with the
  nearest reachable point of every target.
* **The base point when L1 = L2**: every θ1 with ``θ2 = ±π`` reaches it — infinitely many
  solutions. :func:`two_link_ik` raises :class:`InfiniteSolutionsError` (a ``ValueError``)
  by default; ``at_base="choose"`` returns the documented choice ``θ1 = 0, θ2 = ±π`` instead.

Arrays: targets ``(..., 2)`` give solutions ``(..., 2, 2)`` indexed ``[..., branch, joint]``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float
from ikcourse.arm import wrap_angle
from ikcourse.workspace import Reachability, chain_reachability

AtBase = Literal["raise", "choose"]
AT_BASE: tuple[str, ...] = ("raise", "choose")
#: Default slack, relative to L1 + L2, within which a target just outside the annulus counts as on it.
DEFAULT_TOL = 1e-9


class UnreachableError(ValueError):
    """A target lies outside the reachable annulus ``r_min <= r <= r_max`` of the arm.

    Attributes
    ----------
    target : numpy.ndarray, shape (2,)
        The first unreachable target of the batch (row-major order).
    distance : float
        Its distance from the base.
    r_min, r_max : float
        The reach of the arm.
    count : int
        How many targets of the batch are unreachable.
    """

    def __init__(self, message: str, *, target: np.ndarray, distance: float, r_min: float,
                 r_max: float, count: int = 1) -> None:
        super().__init__(message)
        self.target = target
        self.distance = distance
        self.r_min = r_min
        self.r_max = r_max
        self.count = count


class InfiniteSolutionsError(ValueError):
    """The target is the base of an arm with ``L1 = L2``: every θ1 (with θ2 = ±π) reaches it."""


def _lengths(l1, l2) -> tuple[float, float]:
    return positive_float(l1, "l1"), positive_float(l2, "l2")


def reachability(l1: float, l2: float, target: ArrayLike, *, tol: float = DEFAULT_TOL) -> Reachability:
    """Report which targets a 2-link arm can reach, with the nearest reachable point of each.

    Never raises for an unreachable target (bad input still raises ``ValueError``).

    Parameters
    ----------
    l1, l2 : float
        Link lengths, > 0.
    target : array_like, shape (..., 2)
        Target positions ``(x, y)``.
    tol : float
        Slack relative to ``l1 + l2``: a target at most ``tol · (l1 + l2)`` outside the annulus
        counts as reachable (on the boundary).

    Returns
    -------
    Reachability
        The course's one reachability report (:class:`ikcourse.workspace.Reachability`):
        ``reachable``, ``boundary``, ``infinite``, ``nearest``, ``gap``, ``distance`` (from
        the base), ``closest_q`` (a configuration reaching ``nearest``).

    Examples
    --------
    >>> rep = reachability(2.0, 1.0, [[2.0, 0.0], [3.0, 0.0], [0.0, 4.0], [0.5, 0.0]])
    >>> rep
    Reachability(4 targets: 2 reachable (1 on a boundary circle, 0 with infinitely many solutions), 2 unreachable; r_min = 1, r_max = 3)
    >>> rep.reachable.tolist(), rep.boundary.tolist()
    ([True, True, False, False], [False, True, False, False])
    >>> rep.nearest.tolist()
    [[2.0, 0.0], [3.0, 0.0], [0.0, 3.0], [1.0, 0.0]]
    >>> rep.gap.tolist()
    [0.0, 0.0, 1.0, 0.5]
    """
    l1, l2 = _lengths(l1, l2)
    target = as_float_array(target, "target", last_dim=2)
    tol = positive_float(tol, "tol", allow_zero=True)
    return chain_reachability(np.array([l1, l2]), target, tol * (l1 + l2))


def _fmt_point(p: np.ndarray) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def _raise_if_unreachable(rep: Reachability, l1: float, l2: float, what: str = "target") -> None:
    bad = ~rep.reachable
    if not np.any(bad):
        return
    idx = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
    point = np.asarray(rep.target[idx], dtype=float)
    dist = float(rep.distance[idx])
    count = int(bad.sum())
    side = "beyond the outer circle" if dist > rep.r_max else "inside the inner circle"
    more = f" ({count} of the {bad.size} targets are unreachable)" if count > 1 else ""
    raise UnreachableError(
        f"{what} {_fmt_point(point)} is unreachable: its distance from the base is {dist:.6g}, "
        f"{side}; the links L1 = {l1:g}, L2 = {l2:g} reach only {rep.r_min:g} <= r <= {rep.r_max:g}"
        f"{more}. Use reachability() to test targets without raising.",
        target=point, distance=dist, r_min=rep.r_min, r_max=rep.r_max, count=count)


def two_link_ik(l1: float, l2: float, target: ArrayLike, *, tol: float = DEFAULT_TOL,
                at_base: AtBase = "raise") -> np.ndarray:
    """Both closed-form IK solutions of the 2-link planar arm (law of cosines, atan2).

    Parameters
    ----------
    l1, l2 : float
        Link lengths, > 0.
    target : array_like, shape (..., 2)
        Target tip positions ``(x, y)``.
    tol : float
        Slack relative to ``l1 + l2`` for targets rounded just outside the annulus; they are
        solved as if on the boundary (cosines clipped, never NaN).
    at_base : {"raise", "choose"}
        What to do with the base point of an arm with ``l1 = l2`` (infinitely many solutions):
        raise :class:`InfiniteSolutionsError`, or return ``θ1 = 0, θ2 = ±π``.

    Returns
    -------
    numpy.ndarray, shape (..., 2, 2)
        ``[..., branch, joint]`` in radians. Branch 0 (the lecture's): ``θ2 ∈ [0, π]``,
        ``θ1 = γ − β``; branch 1 (its mirror): ``θ2 ∈ [−π, 0]``, ``θ1 = γ + β``;
        θ1 wrapped to (−π, π].

    Raises
    ------
    UnreachableError
        If any target lies outside the annulus ``|l1 − l2| <= r <= l1 + l2`` (plus slack).
    InfiniteSolutionsError
        If a target is the base of an arm with ``l1 = l2`` and ``at_base="raise"``.
    ValueError
        For bad input (non-positive lengths, NaN/inf targets, wrong shapes), naming the argument.

    Examples
    --------
    >>> q = two_link_ik(1.0, 1.0, [1.0, 1.0])
    >>> np.degrees(q).round(6).tolist()          # branch 0, branch 1
    [[0.0, 90.0], [90.0, -90.0]]
    >>> two_link_ik(2.0, 1.0, np.zeros((500, 500, 2)) + 2.0).shape   # a whole grid at once
    (500, 500, 2, 2)
    >>> two_link_ik(2.0, 1.0, [3.0, 0.0]).tolist()   # outer circle: the branches coincide
    [[0.0, 0.0], [0.0, 0.0]]
    >>> two_link_ik(2.0, 1.0, [4.0, 0.0])
    Traceback (most recent call last):
    ...
    ikcourse.geometric.UnreachableError: target (4, 0) is unreachable: its distance from the base is 4, beyond the outer circle; the links L1 = 2, L2 = 1 reach only 1 <= r <= 3. Use reachability() to test targets without raising.
    """
    l1, l2 = _lengths(l1, l2)
    target = as_float_array(target, "target", last_dim=2)
    choice(at_base, "at_base", AT_BASE)
    rep = reachability(l1, l2, target, tol=tol)
    _raise_if_unreachable(rep, l1, l2)
    if at_base == "raise" and np.any(rep.infinite):
        raise InfiniteSolutionsError(
            f"target (0, 0) is the base of an arm with L1 = L2 = {l1:g}: every θ1 with θ2 = ±π "
            f"reaches it (infinitely many solutions). Pass at_base='choose' to get θ1 = 0, θ2 = ±π.")
    return two_link_branches(l1, l2, target)


def two_link_branches(l1: float, l2: float, target: np.ndarray) -> np.ndarray:
    """The formulas of :func:`two_link_ik` without its checks: never raises, never NaN.

    A target outside the annulus gets the branches of its radial projection onto the
    nearer circle (the clipped cosine); the base of an ``L1 = L2`` arm gets ``θ1 = 0``.
    Used where a closed form only seeds an iteration (:meth:`ikcourse.arm.PlanarArm.closed_form`).

    Parameters
    ----------
    l1, l2 : float
        Link lengths, > 0 (not checked).
    target : numpy.ndarray, shape (..., 2)

    Returns
    -------
    numpy.ndarray, shape (..., 2, 2)

    Examples
    --------
    >>> two_link_branches(2.0, 1.0, np.array([4.0, 0.0])).tolist()     # beyond reach: stretched
    [[0.0, 0.0], [0.0, 0.0]]
    """
    x, y = target[..., 0], target[..., 1]
    p = np.hypot(x, y)
    r_min, r_max = abs(l1 - l2), l1 + l2
    # (2)-(3) law of cosines at the elbow, cos θ2 = −cos α = (P² − L1² − L2²) / (2 L1 L2), in
    # half-angle form: tan²(θ2/2) = (1 − cos θ2) / (1 + cos θ2) = (r_max² − P²) / (P² − r_min²).
    # Same angle as π − cos⁻¹(...), but accurate to rounding even next to the boundary circles,
    # where cos⁻¹ of a number near ±1 loses half the digits. Clipping at 0 = clipping the cosine.
    outer = np.maximum((r_max - p) * (r_max + p), 0.0)
    inner = np.maximum((p - r_min) * (p + r_min), 0.0)
    theta2 = 2.0 * np.arctan2(np.sqrt(outer), np.sqrt(inner))
    # (6) law of cosines at the base gives cos β = (L1² + P² − L2²) / (2 L1 P). The code takes β
    # as the angle of the tip seen from link 1, (L1 + L2 cos θ2, L2 sin θ2): the same angle, but
    # computed from θ2 itself, so the triangle stays closed to rounding (with a second
    # independently rounded cosine the tip misses by ~1e-8 near the inner circle). At the base
    # of an L1 = L2 arm the direction is undefined: the documented choice β = 0.
    beta = np.where(p > 0, np.arctan2(l2 * np.sin(theta2), l1 + l2 * np.cos(theta2)), 0.0)
    gamma = np.arctan2(y, x)
    out = np.empty(p.shape + (2, 2))                # [..., branch, joint]
    out[..., 0, 0] = wrap_angle(gamma - beta)
    out[..., 0, 1] = theta2
    out[..., 1, 0] = wrap_angle(gamma + beta)
    out[..., 1, 1] = 0.0 - theta2                   # 0 - x: no -0.0
    return out


def lecture_two_link_ik(l1: float, l2: float, target: ArrayLike) -> np.ndarray:
    """The lecture's formulas exactly as printed, with ``γ = tan⁻¹(y/x)`` — kept to show the pitfall.

    ``θ2 = π − cos⁻¹((L1² + L2² − P²) / (2 L1 L2))``,
    ``θ1 = tan⁻¹(y/x) − cos⁻¹((L1² + P² − L2²) / (2 L1 P))``. Right only for ``x > 0``: for
    ``x < 0`` tan⁻¹ returns the direction of the point opposite the target (off by π), at
    ``x = 0`` it divides by zero, and outside the workspace ``cos⁻¹`` returns NaN. Input is
    checked only for shape and finiteness (a ValueError naming it). Use :func:`two_link_ik`.

    Parameters
    ----------
    l1, l2 : float
    target : array_like, shape (..., 2)

    Returns
    -------
    numpy.ndarray, shape (..., 2)
        ``(θ1, θ2)`` in radians (one branch, the lecture's), NaN where the formulas break.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0])
    >>> arm.fk(lecture_two_link_ik(2.0, 1.0, [1.0, 2.0])).round(6).tolist()     # x > 0: fine
    [1.0, 2.0]
    >>> arm.fk(lecture_two_link_ik(2.0, 1.0, [-1.0, 2.0])).round(6).tolist()    # x < 0: wrong
    [1.0, -2.0]
    """
    l1, l2 = _lengths(l1, l2)
    target = as_float_array(target, "target", last_dim=2)
    x, y = target[..., 0], target[..., 1]
    p2 = x * x + y * y
    with np.errstate(divide="ignore", invalid="ignore"):
        theta2 = np.pi - np.arccos((l1 ** 2 + l2 ** 2 - p2) / (2 * l1 * l2))
        theta1 = np.arctan(y / x) - np.arccos((l1 ** 2 + p2 - l2 ** 2) / (2 * l1 * np.sqrt(p2)))
    return np.stack([theta1, theta2], axis=-1)


def three_link_pose_ik(l1: float, l2: float, l3: float, pose: ArrayLike, *, tol: float = DEFAULT_TOL,
                       at_base: AtBase = "raise") -> np.ndarray:
    """Both closed-form IK solutions of the 3-link planar arm for a tip pose ``(x, y, φ)``.

    The last link must point along φ, so the wrist (joint 3) is at
    ``w = (x − L3 cos φ, y − L3 sin φ)``; :func:`two_link_ik` places the wrist, and
    ``θ3 = φ − θ1 − θ2`` (wrapped to (−π, π]) turns the last link onto φ.

    Parameters
    ----------
    l1, l2, l3 : float
        Link lengths, > 0.
    pose : array_like, shape (..., 3)
        Target poses ``(x, y, φ)``, φ in radians.
    tol, at_base
        As in :func:`two_link_ik`, applied to the wrist point.

    Returns
    -------
    numpy.ndarray, shape (..., 2, 3)
        ``[..., branch, joint]``; the branch is the elbow branch of the wrist problem.

    Raises
    ------
    UnreachableError
        If the wrist point is outside the annulus of the first two links.

    Examples
    --------
    The lecture's Newton-Raphson target for the arm L = (2, 1, 1):

    >>> from ikcourse import PlanarArm
    >>> pose = [0.5, 3.0, 2 * np.pi / 3]
    >>> q = three_link_pose_ik(2.0, 1.0, 1.0, pose)
    >>> q.round(4).tolist()
    [[0.6989, 1.4319, -0.0364], [1.5663, -1.4319, 1.96]]
    >>> bool(np.abs(PlanarArm([2.0, 1.0, 1.0]).residual(q, pose)).max() < 1e-12)
    True
    """
    l1, l2 = _lengths(l1, l2)
    l3 = positive_float(l3, "l3")
    pose = as_float_array(pose, "pose", last_dim=3)
    phi = pose[..., 2]
    wrist = np.stack([pose[..., 0] - l3 * np.cos(phi), pose[..., 1] - l3 * np.sin(phi)], axis=-1)
    rep = reachability(l1, l2, wrist, tol=tol)
    _raise_if_unreachable(rep, l1, l2, what="wrist point (x − L3 cos φ, y − L3 sin φ) =")
    q12 = two_link_ik(l1, l2, wrist, tol=tol, at_base=at_base)
    theta3 = wrap_angle(phi[..., None] - q12.sum(axis=-1))
    return np.concatenate([q12, theta3[..., None]], axis=-1)
