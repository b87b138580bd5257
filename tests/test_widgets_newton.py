"""The click-to-target Newton explorer, driven headlessly with synthetic mouse events."""

import numpy as np
import pytest
from matplotlib.backend_bases import MouseButton, MouseEvent

from ikcourse import PlanarArm, solve
from ikcourse.widgets.newton import NewtonExplorer

from widgetkit import assert_blitted, watch_full_draws


def click(explorer, ax, x, y):
    fig = explorer.figure
    fig.canvas.draw()
    px, py = ax.transData.transform((x, y))
    event = MouseEvent("button_press_event", fig.canvas, px, py, button=MouseButton.LEFT)
    fig.canvas.callbacks.process("button_press_event", event)


def test_click_runs_newton_from_the_current_configuration():
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm)
    start = ex.q.copy()
    n_lines = len(ex.ax.lines) + len(ex.ax_err.lines)
    click(ex, ex.ax, -1.0, 2.2)
    res = ex.result
    assert res is not None and res.success
    # the click's data coordinates became the target (to pixel precision)
    np.testing.assert_allclose(ex.target_marker.get_xydata()[0], [-1.0, 2.2], atol=0.02)
    np.testing.assert_allclose(arm.fk(res.q), ex.target_marker.get_xydata()[0], atol=1e-12)
    # the same answer as solve from the configuration before the click
    expected = solve(arm, ex.target_marker.get_xydata()[0], start, max_iter=ex.max_iter)
    np.testing.assert_allclose(res.history, expected.history, atol=1e-13)
    # the arm is drawn at the final iterate, the tip path has one point per iterate
    assert ex.step.value == ex.step.max == res.iterations
    np.testing.assert_allclose(ex.arm_artist.links.get_xydata(), arm.joint_positions(res.q), atol=1e-12)
    assert ex.path.get_xydata().shape == (res.iterations + 1, 2)
    # the convergence plot: one point per iterate, ‖F‖ on the y axis (log), decreasing at the end
    k, e = ex.error_line.get_xydata().T
    assert k.tolist() == list(range(res.iterations + 1))
    np.testing.assert_allclose(e, np.maximum(res.errors, 1e-17))
    assert ex.ax_err.get_yscale() == "log" and e[-1] < 1e-12 < e[0]
    assert "converged in" in ex.readout.value
    assert len(ex.ax.lines) + len(ex.ax_err.lines) == n_lines      # artists updated in place
    assert ex.play.playing and ex.play.max == res.iterations


def test_step_slider_walks_through_the_iterates():
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm)
    res = ex.solve_to((1.5, 1.5))
    for k in (0, 2, res.iterations):
        ex.step.value = k
        np.testing.assert_allclose(ex.arm_artist.tip.get_xydata()[0], arm.fk(res.history[k]), atol=1e-12)
        np.testing.assert_allclose(ex.error_now.get_xydata()[0], [k, max(res.errors[k], 1e-17)])
        assert f"iterate k = {k}:" in ex.readout.value
    ex.play.value = 1                                   # the play button is linked to the slider
    assert ex.step.value == 1
    np.testing.assert_allclose(ex.tip, arm.fk(res.history[1]), atol=1e-12)


def test_next_click_starts_where_the_last_one_ended():
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm)
    first = ex.solve_to((1.5, 1.5))
    click(ex, ex.ax, 0.5, -2.0)
    np.testing.assert_array_equal(ex.result.history[0], first.q)


def test_unreachable_click_says_so_and_shows_the_closest_point():
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm)
    click(ex, ex.ax, 0.3, 0.2)                           # inside the hole r < 1
    res = ex.result
    assert res.reason == "unreachable" and not res.success
    closest = ex.closest_marker.get_xydata()[0]
    np.testing.assert_allclose(np.hypot(*closest), 1.0, atol=1e-12)       # on the inner circle
    direction = ex.target_marker.get_xydata()[0]
    np.testing.assert_allclose(closest, direction / np.hypot(*direction), atol=1e-12)
    np.testing.assert_allclose(ex.tip, closest, atol=1e-12)
    assert "unreachable" in ex.readout.value and "Closest reachable point" in ex.readout.value
    # a reachable click afterwards clears the marker
    ex.solve_to((1.5, 1.5))
    assert ex.closest_marker.get_xydata().size == 0


def test_a_click_on_the_convergence_plot_shows_that_iterate():
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm)
    click(ex, ex.ax_err, 3.0, 1e-5)                   # nothing solved yet: ignored
    assert ex.result is None and "Click anywhere" in ex.readout.value
    res = ex.solve_to((1.5, 1.5))
    click(ex, ex.ax_err, 1.2, 1e-5)
    assert ex.step.value == 1 and ex.result is res    # no new solve
    np.testing.assert_allclose(ex.tip, arm.fk(res.history[1]), atol=1e-12)
    click(ex, ex.ax_err, 7.9, 1e-5)                   # beyond the last iterate: the last one
    assert ex.step.value == res.iterations


def test_a_click_where_the_browser_test_clicks_changes_the_picture():
    """The real-browser test clicks at 62 % of the width, 38 % of the height of the canvas."""
    ex = NewtonExplorer(PlanarArm([2.0, 1.0]))
    ex.solve_to((-1.0, 2.2))                          # as in the notebook
    canvas = ex.figure.canvas
    canvas.draw()
    before = np.asarray(canvas.buffer_rgba()).copy()
    width, height = canvas.get_width_height()
    event = MouseEvent("button_press_event", canvas, 0.62 * width, (1 - 0.38) * height,
                       button=MouseButton.LEFT)
    canvas.callbacks.process("button_press_event", event)
    canvas.draw()
    assert not np.array_equal(before, np.asarray(canvas.buffer_rgba()))


def test_a_singular_start_is_nudged_and_the_readout_says_so():
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm, q0=[0.3, 0.0])               # elbow straight: J singular
    assert solve(arm, (1.0, 2.0), [0.3, 0.0]).reason == "singular"
    res = ex.solve_to((1.0, 2.0))
    assert ex.nudged and res.success
    np.testing.assert_allclose(res.history[0], [0.3, 0.05])
    assert "J singular" in ex.readout.value and "converged" in ex.readout.value
    ex.solve_to((1.5, 1.5))                                # a regular start: no note
    assert not ex.nudged and "J singular" not in ex.readout.value


def test_an_unreachable_click_does_not_leave_the_explorer_stuck():
    """The closest point outside is the straight arm, where J is singular; the next click works."""
    arm = PlanarArm([2.0, 1.0])
    ex = NewtonExplorer(arm)
    assert ex.solve_to((0.0, 5.0)).reason == "unreachable"
    assert abs(np.sin(ex.q[1])) < 1e-12                    # straight
    assert ex.solve_to((1.0, 2.0)).success


def test_the_headline_of_every_stopping_reason():
    from ikcourse.widgets.newton import _headline
    arm = PlanarArm([2.0, 1.0])
    singular = _headline(solve(arm, (1.0, 2.0), [0.3, 0.0]))
    assert "singular" in singular and "converged" not in singular
    assert "no convergence in 2" in _headline(solve(arm, (1.0, 2.0), [2.5, -2.0], max_iter=2))
    assert "stalled" in _headline(solve(arm, (1.0, 2.0), [0.5, 1.0], tol=1e-300))


def test_three_link_arm_uses_the_pose_task():
    arm = PlanarArm([2.0, 1.0, 1.0])
    ex = NewtonExplorer(arm, phi=2 * np.pi / 3)
    res = ex.solve_to((0.5, 3.0))
    assert res.success
    np.testing.assert_allclose(arm.pose(res.q)[:2], [0.5, 3.0], atol=1e-12)
    assert np.isclose(np.cos(arm.pose(res.q)[2] - 2 * np.pi / 3), 1.0)
    far = ex.solve_to((3.9, 0.0))               # the wrist would be at distance > 3
    assert far.reason == "unreachable" and "tool angle φ = 120°" in ex.readout.value


def test_moves_are_blitted_after_the_first_full_draw():
    ex = NewtonExplorer(PlanarArm([2.0, 1.0]))
    ex.solve_to((1.5, 1.5))
    assert_blitted(ex.figure, lambda: setattr(ex.step, "value", 0), "an iterate move")


def test_bad_arguments():
    with pytest.raises(ValueError, match="arm"):
        NewtonExplorer([1.0, 1.0])
    with pytest.raises(ValueError, match="arm"):
        NewtonExplorer(PlanarArm([1.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="q0"):
        NewtonExplorer(PlanarArm([1.0, 1.0]), q0=[0.0])
    with pytest.raises(ValueError, match="max_iter"):
        NewtonExplorer(PlanarArm([1.0, 1.0]), max_iter=0)
    with pytest.raises(ValueError, match="xy"):
        NewtonExplorer(PlanarArm([1.0, 1.0])).solve_to((1.0, np.nan))


def test_timing_panel_measures_only_when_pressed():
    from ikcourse.widgets.timing import timing_panel
    calls = []
    panel = timing_panel({"fast": lambda: calls.append("f"),
                          "slow": lambda: (calls.append("s"), sum(range(20000)))},
                         repeats=3, per={"slow": 10})
    button, table = panel.children
    assert calls == [] and "Press the button" in table.value
    button.click()
    assert calls.count("f") == 4 and calls.count("s") == 4        # warm-up + 3 repeats
    assert "fast" in table.value and "slow" in table.value and "1.00×" in table.value
    with pytest.raises(ValueError, match="baseline"):
        timing_panel({"a": lambda: None}, baseline="b")
    with pytest.raises(ValueError, match="tasks"):
        timing_panel({})


def test_a_click_is_blitted_unless_the_error_axis_must_grow():
    from matplotlib.backend_bases import MouseButton, MouseEvent

    def explorer_after_a_first_target():
        ex = NewtonExplorer(PlanarArm([2.0, 1.0]))
        ex.solve_to((-1.0, 2.2))
        return ex, watch_full_draws(ex.figure)

    def click(ex, xy):
        canvas = ex.figure.canvas
        x, y = ex.ax.transData.transform(xy)
        canvas.callbacks.process("button_press_event",
                                 MouseEvent("button_press_event", canvas, x, y, button=MouseButton.LEFT))

    ex, draws = explorer_after_a_first_target()
    before = np.asarray(ex.figure.canvas.buffer_rgba()).copy()
    click(ex, (-1.2, 2.0))
    assert ex.result.iterations <= 8 and len(draws) == 1, "an ordinary click caused a full redraw"
    assert not np.array_equal(before, np.asarray(ex.figure.canvas.buffer_rgba()))
    assert ex.ax.title.get_text() == "target (-1.20, 2.00)"
    ex, draws = explorer_after_a_first_target()
    click(ex, (1.5, 1.5))                            # 9 iterations: the error axis grows, new ticks
    assert ex.result.iterations > 8 and len(draws) == 2 and ex.ax_err.get_xlim()[1] > 8.3
