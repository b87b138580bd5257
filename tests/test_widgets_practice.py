"""Notebook 10's explorers, driven headlessly: synthetic clicks and drags, slider moves, blitting."""

import numpy as np
import pytest
from matplotlib.backend_bases import MouseButton, MouseEvent

from ikcourse import IKResult, PlanarArm, solve
from ikcourse.widgets.practice import SLIDER_STEPS, SecondaryGainExplorer, SecondaryRun, SolverGallery

from widgetkit import assert_blitted

ARM = PlanarArm([2.0, 1.0, 1.0])
Q0 = np.array([0.3, 0.3, 0.3])
LIMITS = np.array([[-np.pi, np.pi], [-1.0, 1.0], [-1.0, 1.0]])


def _lm(arm, target, q0):
    return solve(arm, target, q0, method="lm", tol=1e-9, max_iter=100)


def _limited(arm, target, q0):
    return solve(arm, target, q0, method="lm", tol=1e-9, max_iter=100, bounds=LIMITS)


def _dls(arm, target, q0):
    return solve(arm, target, q0, method="dls", damping=0.2, tol=1e-9, max_iter=400)


def _gallery(**kw):
    return SolverGallery(ARM, {"LM": _lm, "DLS": _dls, "LM in limits": _limited}, Q0, bounds=LIMITS, **kw)


def mouse(ex, kind, ax, x, y, button=MouseButton.LEFT):
    canvas = ex.figure.canvas
    px, py = ax.transData.transform((x, y))
    canvas.callbacks.process(kind, MouseEvent(kind, canvas, px, py, button=button))


def test_a_click_solves_in_every_panel_from_the_same_start():
    ex = _gallery()
    ex.figure.canvas.draw()
    n_lines = [len(ax.lines) for ax in ex.axes]
    mouse(ex, "button_press_event", ex.axes[1], -1.0, 2.5)          # any panel sets the target
    mouse(ex, "button_release_event", ex.axes[1], -1.0, 2.5)
    assert set(ex.results) == {"LM", "DLS", "LM in limits"}
    target = ex.targets[0].get_xydata()[0]
    np.testing.assert_allclose(target, [-1.0, 2.5], atol=0.03)       # pixel precision
    for k, (name, res) in enumerate(ex.results.items()):
        # the same answer as the solver run by hand from q0: every solver started at Q0
        again = ex.solvers[name](ARM, target, Q0)
        np.testing.assert_allclose(res.q, again.q, atol=1e-12)
        np.testing.assert_allclose(ex.arm_artists[k].links.get_xydata(), ARM.joint_positions(res.q), atol=1e-12)
        np.testing.assert_allclose(ex.targets[k].get_xydata()[0], target)
        assert f"{int(res.iterations)} iterations" in ex.captions[k]
    assert ex.results["LM"].success and np.linalg.norm(ARM.fk(ex.results["LM"].q) - target) <= 1e-9
    assert "LM: converged" in ex.captions[0]
    fewest = min(ex.results, key=lambda m: (not ex.results[m].success, ex.results[m].iterations))
    assert f"target ({target[0]:.2f}, {target[1]:.2f})" in ex.readout.value and f"fewest iterations {fewest}" in ex.readout.value
    assert [len(ax.lines) for ax in ex.axes] == n_lines              # artists moved, none added


def test_the_captions_report_the_joint_limits():
    ex = _gallery()
    res = ex.solve_to((-1.0, 2.5))
    free, limited = res["LM"], res["LM in limits"]
    inside = lambda q: bool(np.all((LIMITS[:, 0] <= q) & (q <= LIMITS[:, 1])))
    assert inside(limited.q) and "limits kept" in ex.captions[2]
    wrapped = (free.q + np.pi) % (2 * np.pi) - np.pi                    # LIMITS span less than a turn
    expected = "limits kept" if inside(wrapped) else "limits broken by"
    assert expected in ex.captions[0]


def test_the_results_table_has_a_column_per_panel_and_the_figure_no_text_to_blit():
    ex = _gallery()
    ex.solve_to((-1.0, 2.5))
    table = ex.readout.value[ex.readout.value.index("<table"):]
    assert table.count("<td") == len(ex.solvers) == len(ex.captions)
    for name, caption, column in zip(ex.solvers, ex.captions, table.split("<td")[1:]):
        lines = caption.split("\n")
        assert lines[0] == f"{name}: {ex.results[name].reason}" and len(lines) == 3
        assert f">{name}</b>: {ex.results[name].reason}<br>{lines[1]}<br>{lines[2]}</td>" in column
    assert not [a for a in ex._animated if hasattr(a, "get_text")]     # no text re-rendered on a move
    ex.solve_to((-1.2, 2.4))                                            # the table follows the new target
    assert "target (-1.20, 2.40)" in ex.readout.value
    assert all(f"{c.split(chr(10))[1]}<br>{c.split(chr(10))[2]}</td>" in ex.readout.value for c in ex.captions)


def test_limits_are_judged_modulo_whole_turns():
    ex = _gallery()
    q = np.array([2 * np.pi + 0.1, 0.5 - 2 * np.pi, 0.2])              # inside, two joints a turn away
    fake = lambda arm, t, q0: IKResult(q=q.copy(), success=True, iterations=0, residual=0.0, reason="converged",
                                        history=None, errors=None, reached=arm.fk(q))
    ex.solvers = {"LM": fake, "DLS": fake, "LM in limits": fake}
    ex.solve_to(ARM.fk(q))
    assert all("limits kept" in c for c in ex.captions)
    q[1] = 1.5                                                           # 0.5 rad past its upper limit 1
    ex.solve_to(ARM.fk(q))
    assert "limits broken by 29°" in ex.captions[0]


def test_a_drag_follows_the_mouse_and_stops_at_release():
    ex = _gallery()
    ex.figure.canvas.draw()
    ax = ex.axes[0]
    mouse(ex, "button_press_event", ax, 1.0, 2.0)
    first = ex.results["LM"].q.copy()
    mouse(ex, "motion_notify_event", ax, 2.0, 1.5)
    np.testing.assert_allclose(ex.targets[0].get_xydata()[0], [2.0, 1.5], atol=0.03)
    assert not np.allclose(ex.results["LM"].q, first)
    mouse(ex, "button_release_event", ax, 2.0, 1.5)
    moved = ex.results["LM"].q.copy()
    mouse(ex, "motion_notify_event", ax, -2.0, -1.0)                # no button held: nothing happens
    np.testing.assert_array_equal(ex.results["LM"].q, moved)


def test_gallery_moves_are_blitted_after_the_first_draw():
    ex = _gallery(target=(1.0, 2.0))
    assert_blitted(ex.figure, lambda: ex.solve_to((-2.0, -1.0)), "a new target")


def test_gallery_rejects_bad_input():
    with pytest.raises(ValueError, match="arm"):
        SolverGallery([2.0, 1.0], {"LM": _lm}, Q0)
    with pytest.raises(ValueError, match="solvers"):
        SolverGallery(ARM, {}, Q0)
    with pytest.raises(ValueError, match="solvers"):
        SolverGallery(ARM, {"LM": 3}, Q0)
    with pytest.raises(ValueError, match="q0"):
        SolverGallery(ARM, {"LM": _lm}, [0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="bounds"):
        SolverGallery(ARM, {"LM": _lm}, Q0, bounds=[[0, 1]])
    with pytest.raises(ValueError, match="xy"):
        _gallery().solve_to((1.0, 2.0, 3.0))


# ---------------------------------------------------------------------------- secondary gain
def _toy_run(k):
    """The last joint turns at rate k; the tip error is 1e-12; H = k t."""
    t = np.linspace(0.0, 2.0, 21)
    q = np.stack([np.zeros_like(t), np.ones_like(t), k * t], axis=-1)
    return SecondaryRun(t, q, np.full_like(t, 1e-12), k * t)


def test_the_slider_reruns_and_redraws_in_place():
    calls = []
    ex = SecondaryGainExplorer(ARM, lambda k: calls.append(k) or _toy_run(k), gains=(0.0, 4.0), gain=1.0,
                               objective="H (toy)")
    assert calls[:2] == [0.0, 4.0] and calls[-1] == 1.0              # both ends fix the axes, then the start
    n_lines = sum(len(a.lines) for a in (ex.ax_arm, ex.ax_err, ex.ax_sec))
    ex.slider.value = 3.0
    assert calls[-1] == 3.0
    np.testing.assert_allclose(ex.secondary_line.get_ydata(), 3.0 * ex.current.t)
    np.testing.assert_allclose(ex.error_line.get_ydata(), 1e-12)
    last = ex.strobe[-1]
    np.testing.assert_allclose(last.links.get_xydata(), ARM.joint_positions(ex.current.q[-1]), atol=1e-12)
    np.testing.assert_allclose(ex.tip_path.get_xydata(), ARM.fk(ex.current.q), atol=1e-12)
    assert "k₀ = 3.00" in ex.readout.value and "H from 0.000 to 6.000" in ex.readout.value
    assert sum(len(a.lines) for a in (ex.ax_arm, ex.ax_err, ex.ax_sec)) == n_lines
    # the axes were sized for the whole slider range: the largest gain's curve fits
    assert ex.ax_sec.get_ylim()[1] >= 8.0 and ex.ax_err.get_yscale() == "log"


def test_secondary_moves_are_blitted():
    ex = SecondaryGainExplorer(ARM, _toy_run, gains=(0.0, 4.0), gain=1.0)
    assert_blitted(ex.figure, lambda: setattr(ex.slider, "value", 4.0), "a k₀ move")


def test_batched_runs_every_slider_step_once_and_a_move_only_draws():
    calls = []

    def runs(gains):
        calls.append(np.array(gains))
        return [_toy_run(k) for k in gains]
    ex = SecondaryGainExplorer(ARM, runs, gains=(0.0, 4.0), gain=1.2, batched=True)
    assert len(calls) == 1 and np.array_equal(calls[0], np.linspace(0.0, 4.0, SLIDER_STEPS + 1))
    np.testing.assert_allclose(ex.secondary_line.get_ydata(), 1.2 * ex.current.t)
    for value in (0.0, 3.2, 4.0, 0.08):                         # slider steps: looked up, not run
        ex.slider.value = value
        assert len(calls) == 1
        np.testing.assert_allclose(ex.secondary_line.get_ydata(), value * ex.current.t, atol=1e-12)
        assert f"k₀ = {value:.2f}" in ex.readout.value
    # a step as the browser's slider computes it (a few ulps off linspace) is still that step
    ex.slider.value = 0.0 + 37 * (4.0 / SLIDER_STEPS)
    assert len(calls) == 1 and ex.current is ex._step_runs[37]
    ex.slider.value = 1.234                                     # off the steps (set from code): run alone
    assert len(calls) == 2 and calls[-1].tolist() == [1.234]
    np.testing.assert_allclose(ex.secondary_line.get_ydata(), 1.234 * ex.current.t)
    # the same figure as the one-gain explorer shows for the same value
    one = SecondaryGainExplorer(ARM, _toy_run, gains=(0.0, 4.0), gain=1.2)
    one.slider.value = ex.slider.value = 3.2
    for a, b in [(ex.secondary_line, one.secondary_line), (ex.error_line, one.error_line), (ex.tip_path, one.tip_path)]:
        np.testing.assert_array_equal(a.get_xydata(), b.get_xydata())
    assert ex.ax_sec.get_ylim() == one.ax_sec.get_ylim() and ex.ax_err.get_ylim() == one.ax_err.get_ylim()
    assert_blitted(ex.figure, lambda: setattr(ex.slider, "value", 2.0), "a batched k₀ move")


def test_batched_on_notebook_10s_circle_shows_the_runs_of_follow_diffik():
    from ikcourse.diffik import follow_diffik, follow_diffik_gains
    from ikcourse.trajectory import circle_path, sample_times, time_scaling
    arm7 = PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
    t = sample_times(4.0, 60)
    circle = circle_path([2.0, 1.5], 1.0, time_scaling(t, 4.0)[0])
    q0 = solve(arm7, circle[0], np.full(7, 0.3), method="lm", tol=1e-12, max_iter=100).q

    def runs(gains):
        return [SecondaryRun(r.t, r.q, r.error, r.objective)
                for r in follow_diffik_gains(arm7, circle, q0, t, gains, secondary="manipulability")]
    ex = SecondaryGainExplorer(arm7, runs, gains=(0.0, 10.0), gain=2.0, batched=True)
    ex.slider.value = 7.4
    r = follow_diffik(arm7, circle, q0, t, "ignore", secondary="manipulability", secondary_gain=7.4)
    np.testing.assert_array_equal(ex.current.q, r.q)
    np.testing.assert_array_equal(ex.secondary_line.get_ydata(), r.objective)


def test_batched_rejects_a_run_that_is_not_one_per_gain():
    with pytest.raises(ValueError, match="run"):
        SecondaryGainExplorer(ARM, lambda ks: [_toy_run(k) for k in ks[:-1]], gains=(0.0, 1.0), gain=0.5,
                              batched=True)
    with pytest.raises(ValueError, match="SecondaryRun"):
        SecondaryGainExplorer(ARM, lambda ks: [None] * len(ks), gains=(0.0, 1.0), gain=0.5, batched=True)
    with pytest.raises(ValueError, match="batched"):
        SecondaryGainExplorer(ARM, _toy_run, gains=(0.0, 1.0), gain=0.5, batched="yes")


def test_secondary_explorer_rejects_bad_input():
    with pytest.raises(ValueError, match="arm"):
        SecondaryGainExplorer("arm", _toy_run)
    with pytest.raises(ValueError, match="run"):
        SecondaryGainExplorer(ARM, 3)
    with pytest.raises(ValueError, match="gains"):
        SecondaryGainExplorer(ARM, _toy_run, gains=(2.0, 1.0), gain=1.5)
    with pytest.raises(ValueError, match="gain"):
        SecondaryGainExplorer(ARM, _toy_run, gains=(0.0, 1.0), gain=2.0)
    with pytest.raises(ValueError, match="SecondaryRun"):
        SecondaryGainExplorer(ARM, lambda k: None, gains=(0.0, 1.0), gain=0.5)
    with pytest.raises(ValueError, match="strobe"):
        SecondaryGainExplorer(ARM, _toy_run, strobe=1)
