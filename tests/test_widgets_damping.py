"""The damping and self-motion explorers, driven headlessly: sliders and clicks redraw in place."""

import numpy as np
import pytest
from matplotlib.backend_bases import MouseButton, MouseEvent

from ikcourse import PlanarArm, solve
from ikcourse.redundancy import null_direction, self_motion
from ikcourse.widgets.damping import DampingExplorer
from ikcourse.widgets.nullspace import NullSpaceExplorer

from widgetkit import watch_full_draws

ARM3 = PlanarArm([2.0, 1.0, 1.0])
TARGET = np.array([3.9, 0.4, 0.1])


def click(ex, x, y):
    ex.figure.canvas.draw()
    px, py = ex.ax.transData.transform((x, y))
    ev = MouseEvent("button_press_event", ex.figure.canvas, px, py, button=MouseButton.LEFT)
    ex.figure.canvas.callbacks.process("button_press_event", ev)


def test_lambda_slider_resolves_and_redraws_in_place():
    ex = DampingExplorer(ARM3, TARGET, damping=0.3)
    lines = list(ex.ax.lines) + list(ex.ax_e.lines)
    path_before = ex.path.get_xydata().copy()
    ex.slider.value = 0.02
    assert list(ex.ax.lines) + list(ex.ax_e.lines) == lines        # same artists, new data
    ref = solve(ARM3, TARGET, np.zeros(3), method="dls", damping=ex.damping, tol=1e-10, max_iter=60)
    np.testing.assert_allclose(ex.path.get_xydata(), ARM3.fk(ref.history), atol=1e-12)
    np.testing.assert_allclose(ex.curve.get_ydata(), np.maximum(ref.errors, 1e-14), atol=0)
    assert not np.array_equal(path_before, ex.path.get_xydata())
    np.testing.assert_allclose(ex.final_arm.tip.get_xydata()[0], ARM3.fk(ref.q), atol=1e-12)
    assert f"λ = {ex.damping:.3g}" in ex.readout.value and ref.reason in ex.readout.value
    assert ex.bound_line.get_ydata()[0] == pytest.approx(ref.errors[0] / (2 * ex.damping))
    ex.figure.canvas.draw()


def test_the_bound_holds_for_every_lambda_and_pinv_jumps():
    ex = DampingExplorer(ARM3, TARGET)
    pinv_steps = np.linalg.norm(np.diff(ex.pinv.history, axis=0), axis=-1)
    for lam in (0.001, 0.01, 0.1, 0.3, 1.0, 3.0):
        ex.slider.value = lam
        assert ex.max_step <= ex.bound * (1 + 1e-12)
    ex.slider.value = 0.3
    assert pinv_steps.max() > 10 * ex.max_step
    np.testing.assert_allclose(ex.pinv_path.get_xydata(), ARM3.fk(ex.pinv.history), atol=1e-12)


def test_click_moves_the_target_and_keeps_the_tool_angle():
    ex = DampingExplorer(ARM3, TARGET)
    click(ex, 1.0, 2.5)
    np.testing.assert_allclose(ex.target, [1.0, 2.5, 0.1], atol=1e-9)
    np.testing.assert_allclose(ex.target_marker.get_xydata()[0], [1.0, 2.5], atol=1e-9)
    assert ex.result.success
    np.testing.assert_allclose(ARM3.pose(ex.result.q), [1.0, 2.5, 0.1], atol=1e-9)
    ev = MouseEvent("button_press_event", ex.figure.canvas, 1, 1, button=MouseButton.LEFT)
    ex.figure.canvas.callbacks.process("button_press_event", ev)   # outside the axes
    np.testing.assert_allclose(ex.target, [1.0, 2.5, 0.1], atol=1e-9)


def test_damping_explorer_position_task_and_bad_input():
    ex = DampingExplorer(PlanarArm([2.0, 1.0]), [2.9, 0.3], damping=0.1)
    assert ex.result.history.shape[1] == 2
    assert "application/vnd.jupyter.widget-view+json" in ex._repr_mimebundle_()
    with pytest.raises(ValueError, match="arm"):
        DampingExplorer([1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="target"):
        DampingExplorer(ARM3, [np.nan, 1.0, 0.0])
    with pytest.raises(ValueError, match="damping"):
        DampingExplorer(ARM3, TARGET, damping=0.0)


def test_self_motion_keeps_the_tip_and_moves_the_elbow():
    q = np.array([0.3, 0.6, 0.9])
    path = self_motion(ARM3, q, length=2.0, steps=100)
    np.testing.assert_array_equal(path[100], q)
    assert np.abs(ARM3.fk(path) - ARM3.fk(q)).max() < 1e-9
    elbows = ARM3.joint_positions(path)[:, 1]
    assert np.ptp(elbows[:, 0]) > 0.5 or np.ptp(elbows[:, 1]) > 0.5
    # consecutive samples are close: a continuous path, roughly 0.02 rad apart
    gaps = np.linalg.norm(np.diff(path, axis=0), axis=-1)
    assert gaps.max() < 0.03 and gaps.min() > 0.01
    # the direction really is the null space, checked against the SVD
    v = null_direction(ARM3.jacobian(q))
    sv = np.linalg.svd(ARM3.jacobian(q))[2][-1]
    assert abs(abs(v @ sv) - 1) < 1e-12


def test_null_space_explorer_slider_moves_the_arm_not_the_tip():
    ex = NullSpaceExplorer(ARM3, [0.3, 0.6, 0.9], length=1.5, steps=60)
    tip0 = ex.arm_artist.tip.get_xydata()[0].copy()
    elbow0 = ex.arm_artist.links.get_xydata()[1].copy()
    ex.figure.canvas.draw()
    for s in (-1.5, -0.4, 0.7, 1.5):
        ex.slider.value = s
        i = int(round((s + 1.5) / 1.5 * 60))
        np.testing.assert_allclose(ex.q, ex.path[i])
        np.testing.assert_allclose(ex.arm_artist.tip.get_xydata()[0], tip0, atol=1e-9)
        assert ex.tip_error < 1e-9 and "< 1e-9" in ex.readout.value
    assert np.linalg.norm(ex.arm_artist.links.get_xydata()[1] - elbow0) > 0.3
    with pytest.raises(ValueError, match="arm"):
        NullSpaceExplorer(PlanarArm([1.0, 1.0]), [0.1, 0.2])
    with pytest.raises(ValueError, match="q"):
        NullSpaceExplorer(ARM3, [0.1, 0.2])


def test_timing_panel_measures_only_on_click():
    from ikcourse.widgets.damping import solve_timing_panel

    targets = ARM3.pose(np.random.default_rng(0).uniform(-np.pi, np.pi, (50, 3)))
    panel = solve_timing_panel(ARM3, targets, np.full(3, 0.3), ["newton", "dls", "lm"], tol=1e-10)
    button, table = panel.children
    assert "µs" not in table.value and "not stored" in table.value
    button.click()
    for name in ("newton", "dls", "lm"):
        assert f"<td>{name}</td>" in table.value
    assert table.value.count("µs") == 3 and "50 batched" in table.value


def test_slider_and_click_are_blitted_not_redrawn():
    ex = DampingExplorer(ARM3, TARGET, damping=0.3)
    canvas = ex.figure.canvas
    full = watch_full_draws(ex.figure)
    assert len(full) == 1 and ex._background is not None
    before = np.asarray(canvas.buffer_rgba()).copy()
    ex.slider.value = 0.05
    assert len(full) == 1, "a λ move caused a full redraw"
    after = np.asarray(canvas.buffer_rgba()).copy()
    assert not np.array_equal(before, after)        # the DLS path and curves changed on screen
    px, py = ex.ax.transData.transform((3.0, 1.5))
    canvas.callbacks.process("button_press_event",
                             MouseEvent("button_press_event", canvas, px, py, button=MouseButton.LEFT))
    assert len(full) == 1, "a click caused a full redraw"
    assert not np.array_equal(after, np.asarray(canvas.buffer_rgba()))
    np.testing.assert_allclose(ex.target_marker.get_xydata()[0], [3.0, 1.5])


# ---------------------------------------------------------------------------- solve_one = solve
FIELDS = ("reason", "success", "iterations", "residual", "attempts", "method", "tol", "total_iterations")


def same_result(a, b) -> bool:
    """Every field of two IKResults equal, arrays bit for bit (q, history, errors, reached)."""
    return (all(getattr(a, f) == getattr(b, f) for f in FIELDS)
            and all(np.array_equal(getattr(a, f), getattr(b, f)) for f in ("q", "history", "errors", "reached")))


def solve_cases():
    """Targets FK(random θ) (some pushed 30 % out: unreachable), both tasks, random and singular
    starts, λ log-uniform over the slider's range; dls and pinv. Seeded."""
    rng = np.random.default_rng(17)
    for arm in (PlanarArm([2.0, 1.0]), ARM3, PlanarArm([1.0, 0.9, 0.8, 0.7])):
        for trial in range(40):
            pose = arm.n > 2 and trial % 2 == 0
            q_true = rng.uniform(-np.pi, np.pi, arm.n)
            target = arm.pose(q_true) if pose else arm.fk(q_true)
            if trial % 5 == 0:
                target = target * 1.3
            q0 = np.zeros(arm.n) if trial % 4 == 0 else rng.uniform(-np.pi, np.pi, arm.n)
            yield arm, target, q0, "dls", float(10 ** rng.uniform(-3, 0.5))
            yield arm, target, q0, "pinv", None
    for trial in range(20):            # more task rows than joints: the n x n system JᵀJ + λ²I
        arm = PlanarArm([1.5, 1.0])
        target = arm.pose(rng.uniform(-np.pi, np.pi, 2)) * (1.3 if trial % 5 == 0 else 1.0)
        q0 = rng.uniform(-np.pi, np.pi, 2)
        yield arm, target, q0, "dls", float(10 ** rng.uniform(-3, 0.5))
        yield arm, target, q0, "pinv", None


def test_solve_one_gives_solve_s_numbers_bit_for_bit():
    from ikcourse.widgets.damping import _plain_run, solve_one
    plain = 0
    reasons = set()
    for arm, target, q0, method, lam in solve_cases():
        kw = {} if lam is None else {"damping": lam}
        fast = solve_one(arm, target, q0, method, tol=1e-10, max_iter=60, **kw)
        ref = solve(arm, target, q0, method=method, tol=1e-10, max_iter=60, **kw)
        assert same_result(fast, ref), (arm, target.tolist(), q0.tolist(), method, lam)
        plain += _plain_run(arm, target, q0, method, 1e-10, 60, lam) is not None
        reasons.add(fast.reason)
    assert plain >= 230            # most of the 280 went through the plain loop, not solve
    assert {"converged", "max_iter", "unreachable"} <= reasons
    # the lecture's target from the singular home position, as notebook 07 shows it
    ex = DampingExplorer(ARM3, TARGET, damping=0.3)
    for lam in (0.3, 0.35, 0.01):
        ex.slider.value = lam
        ref = solve(ARM3, TARGET, np.zeros(3), method="dls", damping=lam, tol=1e-10, max_iter=60)
        assert same_result(ex.result, ref)
    assert same_result(ex.pinv, solve(ARM3, TARGET, np.zeros(3), method="pinv", tol=1e-10, max_iter=60))


def test_the_comparison_catches_a_wrong_answer():
    from ikcourse.widgets.damping import solve_one
    fast = solve_one(ARM3, TARGET, np.zeros(3), "dls", tol=1e-10, max_iter=60, damping=0.3)
    assert same_result(fast, solve(ARM3, TARGET, np.zeros(3), method="dls", tol=1e-10, max_iter=60, damping=0.3))
    # a λ one part in 10^12 off gives other bits; so does one iterate, or one error, changed by an ulp
    assert not same_result(fast, solve(ARM3, TARGET, np.zeros(3), method="dls", tol=1e-10, max_iter=60,
                                       damping=0.3 * (1 + 1e-12)))
    from dataclasses import replace
    errors = fast.errors.copy()
    errors[7] = np.nextafter(errors[7], np.inf)
    assert not same_result(fast, replace(fast, errors=errors))
    history = fast.history.copy()
    history[3, 1] = np.nextafter(history[3, 1], -np.inf)
    assert not same_result(fast, replace(fast, history=history))
    assert not same_result(fast, replace(fast, iterations=fast.iterations - 1))
