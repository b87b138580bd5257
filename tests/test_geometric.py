"""Closed-form IK of the 2-link arm (and the 3-link pose): both branches, quadrants, edges, errors."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ikcourse import PlanarArm, wrap_angle
from ikcourse.geometric import (InfiniteSolutionsError, UnreachableError, lecture_two_link_ik,
                                reachability, three_link_pose_ik, two_link_ik)
from strategies import lengths

EXACT = 1e-12


@st.composite
def arm_and_reachable_target(draw):
    l1, l2 = draw(lengths), draw(lengths)
    r_min, r_max = abs(l1 - l2), l1 + l2
    r = draw(st.floats(0.0, 1.0)) * (r_max - r_min) + r_min
    phi = draw(st.floats(-np.pi, np.pi))
    return l1, l2, np.array([r * np.cos(phi), r * np.sin(phi)])


def fk_error(l1, l2, q, target):
    return np.linalg.norm(PlanarArm([l1, l2]).fk(q) - np.asarray(target)[..., None, :], axis=-1)


@given(arm_and_reachable_target())
def test_both_branches_reach_the_target(case):
    l1, l2, target = case
    if np.hypot(*target) == 0:              # L1 = L2 drawn with r = 0: covered by its own test
        return
    q = two_link_ik(l1, l2, target)
    assert q.shape == (2, 2)
    assert fk_error(l1, l2, q, target).max() <= EXACT * (l1 + l2)
    assert 0 <= q[0, 1] <= np.pi and -np.pi <= q[1, 1] <= 0         # branch 0: θ2 >= 0
    assert np.all(np.abs(q[:, 0]) <= np.pi)                          # θ1 wrapped
    assert q[0, 1] == -q[1, 1]                                       # mirror images


@given(st.lists(arm_and_reachable_target(), min_size=1, max_size=1),
       st.integers(0, 10_000))
def test_random_configurations_round_trip_and_one_branch_is_the_original(cases, seed):
    l1, l2, _ = cases[0]
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(-np.pi, np.pi, (200, 2))
    target = PlanarArm([l1, l2]).fk(q_true)
    q = two_link_ik(l1, l2, target)
    assert q.shape == (200, 2, 2)
    assert fk_error(l1, l2, q, target).max() <= EXACT * (l1 + l2)
    # the configuration that made the target is one of the two branches (angles mod 2π)
    gap = np.abs(wrap_angle(q - q_true[:, None, :])).max(axis=-1).min(axis=-1)
    away_from_edges = np.abs(np.sin(q_true[:, 1])) > 1e-3
    assert gap[away_from_edges].max() < 1e-9


def test_all_four_quadrants_and_the_axes():
    arm = PlanarArm([2.0, 1.0])
    targets = np.array([[1.0, 2.0], [-1.0, 2.0], [-1.0, -2.0], [1.0, -2.0],
                        [0.0, 2.0], [0.0, -2.0], [-2.0, 0.0], [2.0, 0.0]])
    q = two_link_ik(2.0, 1.0, targets)
    assert fk_error(2.0, 1.0, q, targets).max() < EXACT
    # the lecture's tan⁻¹ version is right for x > 0 only
    lecture = arm.fk(lecture_two_link_ik(2.0, 1.0, targets))
    ok = np.linalg.norm(lecture - targets, axis=-1) < 1e-9
    assert ok.tolist() == [True, False, False, True, True, True, False, True]
    # for x < 0, tan⁻¹ is off by π: the arm turns half a circle and reaches (−x, −y) instead
    np.testing.assert_allclose(lecture[1:3], -targets[1:3], atol=1e-12)
    np.testing.assert_allclose(lecture_two_link_ik(2.0, 1.0, targets[1]) + [np.pi, 0.0],
                               two_link_ik(2.0, 1.0, targets[1])[0], atol=1e-12)


def test_lecture_formula_equals_branch_zero_for_positive_x():
    rng = np.random.default_rng(3)
    q_true = np.stack([rng.uniform(-1.0, 1.0, 500), rng.uniform(0.1, 3.0, 500)], axis=-1)
    target = PlanarArm([2.0, 1.0]).fk(q_true)
    target = target[target[:, 0] > 0.1]
    np.testing.assert_allclose(lecture_two_link_ik(2.0, 1.0, target), two_link_ik(2.0, 1.0, target)[:, 0],
                               atol=1e-6)  # acos near ±1 loses digits, hence 1e-6


@pytest.mark.parametrize("l1, l2", [(2.0, 1.0), (1.0, 2.0), (1.5, 1.5), (0.3, 4.0)])
def test_boundary_circles_branches_coincide(l1, l2):
    phi = np.linspace(-np.pi, np.pi, 37)
    for r in {l1 + l2, abs(l1 - l2)} - {0.0}:
        target = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)
        q = two_link_ik(l1, l2, target)
        assert fk_error(l1, l2, q, target).max() < EXACT * (l1 + l2)
        # one configuration: the branches agree modulo 2π (θ2 = +π and −π on the inner circle)
        assert np.abs(wrap_angle(q[:, 0] - q[:, 1])).max() < 1e-7
        rep = reachability(l1, l2, target)
        assert rep.reachable.all() and rep.boundary.all() and not rep.infinite.any()
    outer = two_link_ik(l1, l2, [l1 + l2, 0.0])
    assert outer.tolist() == [[0.0, 0.0], [0.0, 0.0]]


def test_just_outside_the_boundary_is_clipped_not_nan():
    l1, l2 = 2.0, 1.0
    for r in (3.0 + 1e-12, 3.0 * (1 + 1e-10), 1.0 - 1e-12, np.nextafter(3.0, 4.0)):
        target = np.array([r * np.cos(0.7), r * np.sin(0.7)])
        q = two_link_ik(l1, l2, target)
        assert np.all(np.isfinite(q))
        assert fk_error(l1, l2, q, target).max() <= abs(np.hypot(*target) - np.clip(np.hypot(*target), 1, 3)) + EXACT
        assert reachability(l1, l2, target).boundary
    with pytest.raises(UnreachableError):
        two_link_ik(l1, l2, [3.0 + 1e-6, 0.0])
    # tol=0: exactly on the circle is fine, a hair outside is not
    two_link_ik(l1, l2, [3.0, 0.0], tol=0.0)
    with pytest.raises(UnreachableError):
        two_link_ik(l1, l2, [np.nextafter(3.0, 4.0), 0.0], tol=0.0)


def test_near_boundary_accuracy_beats_the_plain_arccos():
    rng = np.random.default_rng(0)
    th = rng.uniform(-np.pi, np.pi, 400)
    for l1, l2, r0, sign in [(2.0, 1.0, 3.0, -1), (2.0, 1.0, 1.0, 1), (1.0, 2.0, 1.0, 1), (1.0, 1.0, 0.0, 1)]:
        r = r0 + sign * np.logspace(-16, -1, 400)
        target = np.stack([r * np.cos(th), r * np.sin(th)], axis=-1)
        assert fk_error(l1, l2, two_link_ik(l1, l2, target), target).max() < 1e-14


def test_base_point_with_equal_links():
    with pytest.raises(InfiniteSolutionsError, match="infinitely many") as info:
        two_link_ik(1.5, 1.5, [[1.0, 1.0], [0.0, 0.0]])
    assert isinstance(info.value, ValueError) and not isinstance(info.value, UnreachableError)
    q = two_link_ik(1.5, 1.5, [0.0, 0.0], at_base="choose")
    assert q.tolist() == [[0.0, np.pi], [0.0, -np.pi]]
    assert fk_error(1.5, 1.5, q, [0.0, 0.0]).max() < EXACT
    rep = reachability(1.5, 1.5, [[0.0, 0.0], [1e-300, 0.0]])
    assert rep.infinite.tolist() == [True, False] and rep.reachable.all()
    # arbitrarily close to the base there are exactly two solutions, and they are exact
    q = two_link_ik(1.5, 1.5, [1e-300, 0.0])
    assert fk_error(1.5, 1.5, q, [1e-300, 0.0]).max() < EXACT
    # unequal links: the base is unreachable, not infinite
    with pytest.raises(UnreachableError, match="inside the inner circle"):
        two_link_ik(2.0, 1.0, [0.0, 0.0])


def test_unreachable_error_message_and_attributes():
    with pytest.raises(UnreachableError) as info:
        two_link_ik(2.0, 1.0, [[1.0, 1.0], [0.0, 4.0], [0.2, 0.0]])
    e = info.value
    assert isinstance(e, ValueError)
    msg = str(e)
    assert "(0, 4)" in msg and "distance from the base is 4" in msg and "1 <= r <= 3" in msg
    assert "2 of the 3 targets" in msg
    assert e.distance == 4.0 and (e.r_min, e.r_max) == (1.0, 3.0) and e.count == 2
    np.testing.assert_array_equal(e.target, [0.0, 4.0])


def test_reachability_report_never_raises_and_finds_nearest_points():
    rng = np.random.default_rng(5)
    pts = rng.uniform(-5, 5, (50, 40, 2))
    rep = reachability(2.0, 1.0, pts)
    assert rep.reachable.shape == (50, 40) and rep.nearest.shape == (50, 40, 2)
    d = np.hypot(pts[..., 0], pts[..., 1])
    np.testing.assert_array_equal(rep.reachable, (d >= 1) & (d <= 3))
    near_d = np.hypot(rep.nearest[..., 0], rep.nearest[..., 1])
    assert np.all((near_d >= 1 - 1e-12) & (near_d <= 3 + 1e-12))
    np.testing.assert_allclose(rep.gap, np.maximum(d - 3, 0) + np.maximum(1 - d, 0), atol=1e-12)
    # the nearest point is solvable, so a widget can always draw an arm there
    two_link_ik(2.0, 1.0, rep.nearest)
    assert not rep.all_reachable and reachability(2.0, 1.0, [2.0, 0.0]).all_reachable
    base = reachability(2.0, 1.0, [0.0, 0.0])
    assert base.nearest.tolist() == [1.0, 0.0] and "0 reachable" in repr(base)


@pytest.mark.parametrize("bad, match", [
    (dict(l1=0.0), "l1"), (dict(l1=-1.0), "l1"), (dict(l2=np.nan), "l2"), (dict(l2="a"), "l2"),
    (dict(target=[np.nan, 1.0]), "target"), (dict(target=[np.inf, 1.0]), "target"),
    (dict(target=[1.0, 1.0, 1.0]), "target"), (dict(target=1.0), "target"), (dict(target="xy"), "target"),
    (dict(tol=-1.0), "tol"), (dict(at_base="fold"), "at_base"),
])
def test_bad_input_raises_value_error_naming_the_argument(bad, match):
    args = dict(l1=2.0, l2=1.0, target=[1.0, 1.0])
    args.update(bad)
    kwargs = {k: args.pop(k) for k in ("tol", "at_base") if k in args}
    with pytest.raises(ValueError, match=match) as info:
        two_link_ik(args["l1"], args["l2"], args["target"], **kwargs)
    assert not isinstance(info.value, UnreachableError)
    if "at_base" not in kwargs:
        with pytest.raises(ValueError, match=match):
            reachability(args["l1"], args["l2"], args["target"], **kwargs)


# ----------------------------------------------------------------------------- 3-link pose
@given(st.lists(lengths, min_size=3, max_size=3), st.integers(0, 10_000))
def test_three_link_pose_ik_round_trip(ls, seed):
    arm = PlanarArm(ls)
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(-np.pi, np.pi, (100, 3))
    pose = arm.pose(q_true)
    q = three_link_pose_ik(*ls, pose)
    assert q.shape == (100, 2, 3)
    res = arm.residual(q, pose[:, None, :])
    assert np.abs(res).max() <= EXACT * sum(ls)
    assert np.all(q[:, 0, 1] >= 0) and np.all(q[:, 1, 1] <= 0)


def test_three_link_lecture_target_and_errors():
    arm = PlanarArm([2.0, 1.0, 1.0])
    pose = [0.5, 3.0, 2 * np.pi / 3]
    q = three_link_pose_ik(2.0, 1.0, 1.0, pose)
    assert np.abs(arm.residual(q, pose)).max() < EXACT
    with pytest.raises(UnreachableError, match="wrist point"):
        three_link_pose_ik(2.0, 1.0, 1.0, [4.0, 0.0, np.pi])      # wrist at (5, 0)
    with pytest.raises(ValueError, match="l3"):
        three_link_pose_ik(2.0, 1.0, 0.0, pose)
    with pytest.raises(ValueError, match="pose"):
        three_link_pose_ik(2.0, 1.0, 1.0, [0.5, 3.0])
