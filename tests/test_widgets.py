"""The FK explorer, driven headlessly: sliders move the drawing and the readout, in place."""

import numpy as np
import pytest

from ikcourse import PlanarArm
from ikcourse.widgets import FKExplorer, make_figure

from widgetkit import assert_blitted


def test_sliders_move_arm_and_readout_in_place():
    arm = PlanarArm([2.0, 1.0])
    ex = FKExplorer(arm)
    fig = ex.figure
    artists = (ex.arm_artist.links, ex.arm_artist.joints, ex.arm_artist.tip)
    n_lines = len(ex.ax.lines)
    assert "(3.000, 0.000)" in ex.readout.value

    ex.sliders[0].value = 90
    ex.sliders[1].value = -90
    expected = arm.fk(np.radians([90, -90]))          # (1, 2)
    np.testing.assert_allclose(ex.tip, expected, atol=1e-12)
    np.testing.assert_allclose(ex.arm_artist.tip.get_xydata()[0], expected, atol=1e-12)
    np.testing.assert_allclose(ex.arm_artist.links.get_xydata(), arm.joint_positions(np.radians([90, -90])),
                               atol=1e-12)
    assert "(1.000, 2.000)" in ex.readout.value and "φ = 0.0°" in ex.readout.value
    # same figure, same artists, no new lines
    assert ex.figure is fig and len(ex.ax.lines) == n_lines
    assert (ex.arm_artist.links, ex.arm_artist.joints, ex.arm_artist.tip) == artists
    # the trail recorded every position
    assert ex.trail.get_xydata().shape[0] == 3
    fig.canvas.draw()


def test_set_q_and_display_bundle():
    ex = FKExplorer(PlanarArm([1.0, 1.0, 1.0]), q0=[0.1, 0.2, 0.3], trace=False)
    np.testing.assert_allclose(ex.q, [0.1, 0.2, 0.3])
    ex.set_q([0.0, np.pi / 2, 0.0])
    assert [s.value for s in ex.sliders] == pytest.approx([0.0, 90.0, 0.0])
    assert "(1.000, 2.000)" in ex.readout.value
    bundle = ex._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle


def test_making_a_widget_figure_leaves_the_backend_alone():
    import matplotlib
    before = matplotlib.get_backend()
    make_figure()
    assert matplotlib.get_backend() == before


def test_explorer_rejects_bad_input():
    with pytest.raises(ValueError, match="arm"):
        FKExplorer([1.0, 1.0])
    with pytest.raises(ValueError, match="q0"):
        FKExplorer(PlanarArm([1.0, 1.0]), q0=[0.0])


def test_moves_after_the_first_draw_are_blitted_not_redrawn():
    ex = FKExplorer(PlanarArm([2.0, 1.0]))
    # the first full render caches the background; the move is blitted and changes the pixels
    assert_blitted(ex.figure, lambda: setattr(ex.sliders[0], "value", 120), "a θ1 move")
    assert ex._background is not None
    # a static export (savefig) still shows the animated arm and does not poison the cache
    import io
    buf = io.BytesIO()
    ex.figure.savefig(buf, format="png")
    assert buf.getvalue()[:8] == b"\x89PNG\r\n\x1a\n" and ex._background is None


def _explorers():
    from ikcourse.widgets.ellipse import EllipseExplorer
    from ikcourse.widgets.ik2 import TwoLinkIKExplorer
    from ikcourse.widgets.velocity import VelocityExplorer
    arm = PlanarArm([2.0, 1.0])
    return {
        "fk": (lambda: FKExplorer(arm), lambda ex: ex.sliders[0]),
        "ik2": (lambda: TwoLinkIKExplorer(arm), lambda ex: ex.sliders[0]),
        "velocity": (lambda: VelocityExplorer(arm), lambda ex: ex.angle_sliders[0]),
        "ellipse": (lambda: EllipseExplorer(arm), lambda ex: ex.sliders[0]),
    }


@pytest.mark.parametrize("name", ["fk", "ik2", "velocity", "ellipse"])
def test_explorers_blit_after_the_first_draw(name):
    make, control = _explorers()[name]
    ex = make()
    slider = control(ex)
    assert_blitted(ex.figure, lambda: setattr(slider, "value", slider.value + 0.7 * (slider.max - slider.value)),
                   f"{name}: a move")


def test_frames_sent_to_the_browser_decode_to_the_canvas_pixels():
    """The course canvas's frames (frame_png): a full frame is the picture, a diff frame drawn
    over the last one (zeros transparent, as ipympl's front end composes it) gives the new one."""
    import io

    from PIL import Image

    from ikcourse.widgets.base import frame_png

    ex = FKExplorer(PlanarArm([2.0, 1.0]), q0=np.radians([40.0, 70.0]))
    canvas = ex.figure.canvas
    canvas.syncing_data_url = False
    sent = []
    canvas.send_binary = sent.append          # what the canvas would send over the comm
    canvas.manager.web_sockets = {canvas}
    canvas.draw()
    picture = lambda: np.asarray(canvas.get_renderer().buffer_rgba()).copy()  # noqa: E731
    shown = np.asarray(Image.open(io.BytesIO(sent[-1])).convert("RGBA"))
    assert canvas._current_image_mode == "full" and np.array_equal(shown, picture())
    ex.sliders[0].value = 55.0                # blitted: a diff frame
    assert canvas._current_image_mode == "diff"
    diff = np.asarray(Image.open(io.BytesIO(sent[-1])).convert("RGBA"))
    composed = np.where(diff[..., 3:] == 0, shown, diff)
    assert np.array_equal(composed, picture()) and not np.array_equal(composed, shown)
    with pytest.raises(ValueError, match="rgba"):
        frame_png(np.zeros((4, 4, 3), dtype=np.uint8))


def test_a_click_does_not_walk_the_artists_for_picking():
    from matplotlib.backend_bases import MouseButton, MouseEvent

    fig = make_figure((3, 3))
    ax = fig.subplots()
    picked = []
    (line,) = ax.plot([0, 1], [0, 1], picker=True)
    fig.canvas.mpl_connect("pick_event", picked.append)
    fig.canvas.draw()
    x, y = ax.transData.transform((0.5, 0.5))
    fig.canvas.callbacks.process("button_press_event",
                                 MouseEvent("button_press_event", fig.canvas, x, y, button=MouseButton.LEFT))
    assert picked == []                       # switched off (no explorer uses picking)
