"""The closed-form IK explorer, driven headlessly: sliders and clicks move both branches in place."""

import numpy as np
import pytest
from matplotlib.backend_bases import MouseButton, MouseEvent

from ikcourse import PlanarArm
from ikcourse.geometric import two_link_ik
from ikcourse.widgets.ik2 import TwoLinkIKExplorer

ARM = PlanarArm([2.0, 1.0])


def tips(ex):
    return np.array([b.tip.get_xydata()[0] for b in ex.branches])


def click(ex, x, y):
    ex.figure.canvas.draw()
    px, py = ex.ax.transData.transform((x, y))
    ev = MouseEvent("button_press_event", ex.figure.canvas, px, py, button=MouseButton.LEFT)
    ex.figure.canvas.callbacks.process("button_press_event", ev)


def test_sliders_draw_both_branches_on_the_target_in_place():
    ex = TwoLinkIKExplorer(ARM, target=(1.5, 1.5))
    n_lines, artists = len(ex.ax.lines), [b.links for b in ex.branches]
    ex.sliders[0].value = -1.0
    ex.sliders[1].value = 2.0
    target = np.array([-1.0, 2.0])
    assert ex.status == "two solutions"
    np.testing.assert_allclose(tips(ex), [target, target], atol=1e-12)
    np.testing.assert_allclose(ex.solutions, two_link_ik(2.0, 1.0, target), atol=1e-15)
    for b, q in zip(ex.branches, ex.solutions):
        np.testing.assert_allclose(b.links.get_xydata(), ARM.joint_positions(q), atol=1e-12)
    # the two elbows are different points, on opposite sides of the base–target line
    elbows = np.array([b.links.get_xydata()[1] for b in ex.branches])
    side = target[0] * elbows[:, 1] - target[1] * elbows[:, 0]     # z of target × elbow
    assert side[0] < 0 < side[1]
    assert ex.solutions[0, 1] > 0 > ex.solutions[1, 1]
    np.testing.assert_allclose(ex.target_marker.get_xydata()[0], target)
    assert ex.nearest_marker.get_xydata().size == 0 and ex.banner.get_text() == ""
    deg = np.degrees(ex.solutions)
    assert f"{deg[0, 0]:8.2f}°" in ex.readout.value and f"{deg[1, 1]:8.2f}°" in ex.readout.value
    assert "< 1e-12" in ex.readout.value and "(-1.000, 2.000)" in ex.readout.value
    assert len(ex.ax.lines) == n_lines and [b.links for b in ex.branches] == artists
    ex.figure.canvas.draw()


def test_unreachable_target_shows_message_and_nearest_point():
    ex = TwoLinkIKExplorer(ARM, target=(1.5, 1.5))
    ex.set_target([0.0, 3.4])
    assert ex.status == "unreachable"
    np.testing.assert_allclose(ex.drawn_point, [0.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(tips(ex), [[0.0, 3.0], [0.0, 3.0]], atol=1e-12)
    assert np.all(np.isfinite(ex.branches[0].links.get_xydata()))
    np.testing.assert_allclose(ex.nearest_marker.get_xydata()[0], [0.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(ex.gap_line.get_xydata(), [[0.0, 3.4], [0.0, 3.0]], atol=1e-12)
    assert "Unreachable: distance 3.400 > r_max = 3" in ex.readout.value
    assert "(0.000, 3.000), 0.400 away" in ex.readout.value
    assert "unreachable" in ex.banner.get_text()
    # inside the hole
    ex.set_target([0.3, -0.4])
    assert ex.status == "unreachable" and "< r_min = 1" in ex.message
    np.testing.assert_allclose(ex.drawn_point, [0.6, -0.8], atol=1e-12)
    # and back: the message and markers go away
    ex.set_target([2.0, 0.5])
    assert ex.status == "two solutions" and ex.banner.get_text() == ""
    assert ex.nearest_marker.get_xydata().size == 0 and "Unreachable" not in ex.readout.value


def test_boundary_and_base_cases():
    ex = TwoLinkIKExplorer(ARM, target=(3.0, 0.0))
    assert ex.status == "boundary" and "outer circle" in ex.message
    np.testing.assert_allclose(ex.solutions[0], ex.solutions[1], atol=1e-12)
    ex.set_target([0.0, -1.0])
    assert ex.status == "boundary" and "inner circle" in ex.message
    eq = TwoLinkIKExplorer(PlanarArm([1.0, 1.0]), target=(0.0, 0.0))
    assert eq.status == "infinite" and "infinitely many" in eq.readout.value
    np.testing.assert_allclose(tips(eq), np.zeros((2, 2)), atol=1e-12)


def test_click_sets_the_target():
    ex = TwoLinkIKExplorer(ARM, target=(1.5, 1.5))
    click(ex, -1.2, -1.7)
    np.testing.assert_allclose(ex.target, [-1.2, -1.7], atol=1e-9)
    np.testing.assert_allclose([s.value for s in ex.sliders], [-1.2, -1.7], atol=1e-9)
    np.testing.assert_allclose(tips(ex), [[-1.2, -1.7]] * 2, atol=1e-9)
    # a click outside the axes changes nothing
    ev = MouseEvent("button_press_event", ex.figure.canvas, 1, 1, button=MouseButton.LEFT)
    ex.figure.canvas.callbacks.process("button_press_event", ev)
    np.testing.assert_allclose(ex.target, [-1.2, -1.7], atol=1e-9)


def test_display_and_bad_input():
    ex = TwoLinkIKExplorer(ARM)
    assert "application/vnd.jupyter.widget-view+json" in ex._repr_mimebundle_()
    with pytest.raises(ValueError, match="arm"):
        TwoLinkIKExplorer(PlanarArm([1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="arm"):
        TwoLinkIKExplorer([1.0, 1.0])
    with pytest.raises(ValueError, match="target"):
        TwoLinkIKExplorer(ARM, target=(np.nan, 1.0))
    with pytest.raises(ValueError, match="target"):
        ex.set_target([1.0])
