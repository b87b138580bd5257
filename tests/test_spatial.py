"""The spatial arm: DH FK against an independent product of elementary transforms, the geometric
Jacobian against finite differences, pose errors, the closed form and the IK branches of the PUMA."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ikcourse.solvers import solve
from ikcourse.spatial import (PUMA560_DH, SpatialArm, as_pose, dh_transform, distinct_solutions, hat,
                              homogeneous, pose_error, pose_matrix, pose_vector, puma560,
                              puma_branch, puma_closed_form, rotation_from_vector, rotation_vector, wrap_joints)

ARM = puma560()


# ---------------------------------------------------------------- independent elementary transforms
def rot_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def rot_x(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def fk_elementary(d, a, alpha, offset, q):
    """⁰Tₙ = Π Rot_z(θi) Trans_z(di) Trans_x(ai) Rot_x(αi), one configuration, plain loops."""
    T = np.eye(4)
    for di, ai, al, off, qi in zip(d, a, alpha, offset, q):
        T = T @ rot_z(qi + off) @ trans(0, 0, di) @ trans(ai, 0, 0) @ rot_x(al)
    return T


lengths = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
angles = st.floats(-np.pi, np.pi, allow_nan=False, allow_infinity=False)


@st.composite
def spatial_arms(draw, n_min=1, n_max=7):
    n = draw(st.integers(n_min, n_max))
    cols = [draw(st.lists(s, min_size=n, max_size=n)) for s in (lengths, lengths, angles, angles)]
    return SpatialArm(*cols)


@settings(max_examples=60, deadline=None)
@given(spatial_arms(), st.data())
def test_fk_equals_product_of_elementary_transforms(arm, data):
    q = data.draw(arrays(float, (5, arm.n), elements=angles))
    T = arm.fk(q)
    for k in range(5):
        np.testing.assert_allclose(T[k], fk_elementary(arm.d, arm.a, arm.alpha, arm.offset, q[k]),
                                   atol=1e-12)
    frames = arm.frames(q)
    np.testing.assert_allclose(frames[..., -1, :, :], T, atol=0)
    np.testing.assert_allclose(arm.joint_positions(q), frames[..., :3, 3], atol=0)
    skel = arm.skeleton(q)
    assert skel.shape == (5, 2 * arm.n + 1, 3)
    np.testing.assert_allclose(skel[..., ::2, :], frames[..., :3, 3], atol=0)


def test_puma_model_matches_corke_reference_poses():
    # qz and qr of Corke's Puma560 (standard DH): positions (a2 + a3, −d3, d4) and (a3, −d3, a2 + d4)
    np.testing.assert_allclose(ARM.fk(np.zeros(6))[:3, 3], [0.4521, -0.15005, 0.4318], atol=1e-12)
    np.testing.assert_allclose(ARM.fk([0, np.pi / 2, -np.pi / 2, 0, 0, 0])[:3, 3],
                               [0.0203, -0.15005, 0.8636], atol=1e-12)
    assert ARM == SpatialArm(**PUMA560_DH) and hash(ARM) == hash(SpatialArm(**PUMA560_DH))
    assert ARM.dh_rows()[3] == (0.0, 0.4318, 0.0, np.pi / 2)


def test_dh_transform_broadcasts_and_is_rigid():
    rng = np.random.default_rng(3)
    theta, alpha = rng.uniform(-np.pi, np.pi, (2, 7, 5))
    A = dh_transform(theta, 0.2, rng.uniform(-1, 1, 5), alpha)
    assert A.shape == (7, 5, 4, 4)
    R = A[..., :3, :3]
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)


# ---------------------------------------------------------------- rotations and pose errors
@settings(max_examples=80, deadline=None)
@given(arrays(float, (3,), elements=st.floats(-1, 1)), st.floats(0.0, np.pi))
def test_rotation_vector_inverts_rodrigues_at_every_angle(axis, angle):
    if np.linalg.norm(axis) < 1e-3:
        axis = np.array([0.0, 0.0, 1.0])
    v = axis / np.linalg.norm(axis) * angle
    R = rotation_from_vector(v)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-13)
    back = rotation_vector(R)
    if angle < np.pi - 1e-6:
        np.testing.assert_allclose(back, v, atol=1e-9)
    else:  # at π, v and −v are the same rotation
        assert min(np.abs(back - v).max(), np.abs(back + v).max()) < 1e-6
    np.testing.assert_allclose(rotation_from_vector(back), R, atol=1e-9)


def test_rotation_vector_near_pi_and_zero_and_batched():
    eps = 1e-9
    for v in ([np.pi - eps, 0, 0], [0, 0, 1e-10], [0.0, 0.0, 0.0], [1.0, 2.0, -2.0]):
        v = np.array(v, dtype=float)
        if np.linalg.norm(v) > np.pi:
            v = v / np.linalg.norm(v) * 3.0
        np.testing.assert_allclose(rotation_vector(rotation_from_vector(v)), v, atol=1e-8)
    rng = np.random.default_rng(0)
    V = rng.normal(size=(4, 5, 3))
    V *= (rng.uniform(0, np.pi, (4, 5)) / np.linalg.norm(V, axis=-1))[..., None]
    np.testing.assert_allclose(rotation_vector(rotation_from_vector(V)), V, atol=1e-10)
    np.testing.assert_allclose(hat(V) @ V[..., None], 0.0, atol=1e-15)


def test_pose_error_and_pose_vector_forms():
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, (20, 6))
    T = ARM.fk(q)
    np.testing.assert_allclose(pose_error(T, T), 0.0, atol=1e-14)
    np.testing.assert_allclose(pose_matrix(pose_vector(T)), T, atol=1e-12)
    # a known offset: the error is exactly the translation and the rotation applied
    dv = np.array([0.0, 0.1, -0.2])
    T2 = homogeneous(rotation_from_vector(dv) @ T[:, :3, :3], T[:, :3, 3] + [0.01, 0, 0])
    np.testing.assert_allclose(pose_error(T2, T), np.broadcast_to([0.01, 0, 0, *dv], (20, 6)), atol=1e-12)
    # the residual is the same for a matrix target and its vector form
    np.testing.assert_allclose(ARM.residual(q[::-1], T), ARM.residual(q[::-1], pose_vector(T)), atol=1e-12)
    np.testing.assert_allclose(ARM.residual(q, T[:, :3, 3]), 0.0, atol=1e-14)


# ---------------------------------------------------------------- the Jacobian
def fd_jacobian(arm, q, h=1e-6):
    """Central differences of FK: position, and the rotation vector of R(q+h) R(q−h)ᵀ."""
    cols = []
    for i in range(arm.n):
        e = np.zeros(arm.n)
        e[i] = h
        Tp, Tm = arm.fk(q + e), arm.fk(q - e)
        lin = (Tp[..., :3, 3] - Tm[..., :3, 3]) / (2 * h)
        ang = rotation_vector(Tp[..., :3, :3] @ np.swapaxes(Tm[..., :3, :3], -1, -2)) / (2 * h)
        cols.append(np.concatenate([lin, ang], -1))
    return np.stack(cols, -1)


@settings(max_examples=40, deadline=None)
@given(spatial_arms(), st.data())
def test_jacobian_matches_finite_differences(arm, data):
    q = data.draw(arrays(float, (4, arm.n), elements=angles))
    J = arm.jacobian(q)
    assert J.shape == (4, 6, arm.n)
    np.testing.assert_allclose(J, fd_jacobian(arm, q), atol=1e-7)
    np.testing.assert_allclose(arm.jacobian(q, task="position"), J[..., :3, :], atol=0)


def test_residual_derivative_is_the_jacobian_at_the_target_and_close_to_it_nearby():
    rng = np.random.default_rng(5)
    q = rng.uniform(-np.pi, np.pi, 6)
    h = 1e-6
    for dist in (0.0, 1e-3, 1e-2, 1e-1):
        target = ARM.fk(q + dist * rng.normal(size=6))
        F = lambda x: ARM.residual(x, target)
        Jfd = np.stack([(F(q + h * e) - F(q - h * e)) / (2 * h) for e in np.eye(6)], -1)
        err = np.linalg.norm(F(q))
        gap = np.abs(Jfd - ARM.jacobian(q)).max()
        assert gap <= 1e-7 + 2.0 * err, (dist, err, gap)   # O(‖error‖): Newton stays quadratic


# ---------------------------------------------------------------- the solver protocol and validation
def test_resolve_task_recognizes_target_shapes():
    assert ARM.resolve_task(np.eye(4)) == "pose"
    assert ARM.resolve_task(np.tile(np.eye(4), (3, 1, 1))) == "pose"
    assert ARM.resolve_task(np.zeros((5, 6))) == "pose"
    assert ARM.resolve_task(np.zeros((4, 3))) == "position"      # four points, not one pose
    assert ARM.resolve_task(np.eye(4), "pose") == "pose"
    with pytest.raises(ValueError, match="target"):
        ARM.resolve_task(np.zeros(4))
    with pytest.raises(ValueError, match="task='position'"):
        ARM.resolve_task(np.eye(4), "position")
    with pytest.raises(ValueError, match="task"):
        ARM.resolve_task(np.eye(4), "orientation")
    with pytest.raises(ValueError, match="homogeneous"):
        ARM.resolve_task(np.diag([1.0, 1.0, -1.0, 1.0]))          # a reflection is no pose
    with pytest.raises(ValueError, match="finite"):
        ARM.residual(np.zeros(6), [np.nan, 0.0, 0.0])


def test_constructor_and_methods_reject_bad_input():
    with pytest.raises(ValueError, match="^d "):
        SpatialArm([], [], [])
    with pytest.raises(ValueError, match="^a "):
        SpatialArm([0.0, 0.0], [1.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="alpha"):
        SpatialArm([0.0], [1.0], [np.inf])
    with pytest.raises(ValueError, match="offset"):
        SpatialArm([0.0], [1.0], [0.0], offset=[0.0, 1.0])
    with pytest.raises(ValueError, match="^q "):
        ARM.fk(np.zeros(5))
    with pytest.raises(ValueError, match="task"):
        ARM.jacobian(np.zeros(6), task="twist")
    with pytest.raises(ValueError, match="T_target"):
        pose_error(np.eye(4), np.zeros((4, 4)))
    with pytest.raises(ValueError, match="R"):
        rotation_vector(np.eye(4))
    with pytest.raises(ValueError, match="target"):
        as_pose(np.eye(3))


# ---------------------------------------------------------------- the wrist singularity
def test_wrist_singularity_det_factorizes_with_sin_theta5():
    rng = np.random.default_rng(2)
    q = rng.uniform(-np.pi, np.pi, (200, 6))
    det = np.linalg.det(ARM.jacobian(q))
    # det J = sin θ5 · g(θ2, θ3): changing θ1, θ4, θ6 or θ5 leaves det / sin θ5 unchanged
    q2 = q.copy()
    q2[:, [0, 3, 5]] = rng.uniform(-np.pi, np.pi, (200, 3))
    q2[:, 4] = rng.uniform(0.2, 1.4, 200)
    ratio = det / np.sin(q[:, 4])
    ratio2 = np.linalg.det(ARM.jacobian(q2)) / np.sin(q2[:, 4])
    np.testing.assert_allclose(ratio, ratio2, rtol=1e-8, atol=1e-12)
    q[:, 4] = 0.0
    assert ARM.manipulability(q).max() < 1e-14
    s = np.linalg.svd(ARM.jacobian(q), compute_uv=False)
    assert s[:, -1].max() < 1e-14 and s[:, -2].min() > 1e-6       # exactly one direction lost


# ---------------------------------------------------------------- all the branches
def _generic_pose(seed):
    q = np.random.default_rng(seed).uniform(-np.pi, np.pi, 6)
    q[4] = np.sign(q[4]) * max(abs(q[4]), 0.3)                      # away from the wrist singularity
    return ARM.fk(q)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_closed_form_gives_eight_distinct_solutions(seed):
    T = _generic_pose(seed)
    Q = puma_closed_form(ARM, T)
    assert Q.shape == (8, 6)
    assert np.abs(ARM.residual(Q, T)).max() < 1e-12
    assert len(distinct_solutions(Q)) == 8
    # the wrist flip pairs: (θ4 + π, −θ5, θ6 + π)
    flip = Q[0::2] + [0, 0, 0, np.pi, 0, np.pi]
    flip[:, 4] *= -1
    np.testing.assert_allclose(wrap_joints(flip - Q[1::2]), 0.0, atol=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_branch_labels_follow_the_closed_form_order(seed):
    Q = puma_closed_form(ARM, _generic_pose(seed))
    b = puma_branch(ARM, Q)
    assert len(set(zip(b["right"].tolist(), b["up"].tolist(), b["flip"].tolist()))) == 8
    # order: shoulder (2) × elbow (2) × wrist (2)
    assert len(set(b["right"][:4].tolist())) == 1 and b["right"][0] != b["right"][4]
    assert np.all(b["flip"][0::2] != b["flip"][1::2])
    for k in (0, 4):
        assert len(set(b["up"][k:k + 2].tolist())) == 1 and b["up"][k] != b["up"][k + 2]


def test_closed_form_reports_unreachable_poses_and_rejects_other_arms():
    T = np.eye(4)
    T[:3, 3] = [2.0, 0.0, 0.0]
    assert np.isnan(puma_closed_form(ARM, T)).all()
    batch = np.stack([T, _generic_pose(0)])
    Q = puma_closed_form(ARM, batch)
    assert Q.shape == (2, 8, 6) and np.isnan(Q[0]).all() and not np.isnan(Q[1]).any()
    with pytest.raises(ValueError, match="PUMA structure"):
        puma_closed_form(SpatialArm(np.zeros(6), np.ones(6), np.zeros(6)), T)
    with pytest.raises(ValueError, match="arm"):
        puma_closed_form("puma", T)


def _branches(T, n_starts, seed=0):
    q0 = np.random.default_rng(seed).uniform(-np.pi, np.pi, (n_starts, 6))
    res = solve(ARM, pose_vector(T), q0, method="newton", tol=1e-10, max_iter=100)
    return res, distinct_solutions(res.q[res.success])


@pytest.mark.parametrize("seed", [0, 1])
def test_every_branch_newton_finds_reaches_the_pose_and_the_count_is_stable(seed):
    T = _generic_pose(seed)
    res, few = _branches(T, 60, seed=10)
    _, many = _branches(T, 300, seed=11)
    assert res.success.mean() > 0.5                                 # not all starts converge
    assert np.abs(ARM.residual(few, T)).max() < 1e-10
    assert np.abs(ARM.residual(many, T)).max() < 1e-10
    assert len(few) == len(many) == 8
    # the same 8 branches as the closed form
    assert len(distinct_solutions(np.vstack([few, puma_closed_form(ARM, T)]))) == 8


def test_distinct_solutions_clusters_modulo_two_pi():
    q = np.array([[0.1, 0.2], [0.1 + 2 * np.pi, 0.2], [0.1 - 1e-9, 0.2 - 4 * np.pi], [0.1, -0.2]])
    out = distinct_solutions(q)
    assert out.shape == (2, 2)
    assert distinct_solutions(np.empty((0, 3))).shape == (0, 3)
    with pytest.raises(ValueError, match="tol"):
        distinct_solutions(q, tol=-1.0)
    with pytest.raises(ValueError, match="q"):
        distinct_solutions(np.zeros(3))


def test_dls_joint_speed_bound_near_the_wrist_singularity():
    """Notebook 09's claim: ‖Jᵀ(JJᵀ + λ²I)⁻¹ v‖ ≤ ‖v‖ / (2λ), while J⁻¹ v grows like 1/sin θ5."""
    rng = np.random.default_rng(4)
    q = rng.uniform(-np.pi, np.pi, (500, 6))
    q[:, 4] = rng.choice([-1, 1], 500) * 10.0 ** rng.uniform(-6, -1, 500)
    J = ARM.jacobian(q)
    v = rng.normal(size=(500, 6))
    for lam in (0.01, 0.05, 0.2):
        q_dot = np.swapaxes(J, -1, -2) @ np.linalg.solve(J @ np.swapaxes(J, -1, -2) + lam**2 * np.eye(6),
                                                          v[..., None])
        ratio = np.linalg.norm(q_dot[..., 0], axis=-1) / np.linalg.norm(v, axis=-1)
        assert ratio.max() <= 1 / (2 * lam) * (1 + 1e-9)
    exact = np.linalg.norm(np.linalg.solve(J, v[..., None])[..., 0], axis=-1) / np.linalg.norm(v, axis=-1)
    assert exact[np.abs(q[:, 4]) < 1e-5].min() > 1e2          # the inverse blows up
