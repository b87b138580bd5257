"""The spatial explorer, driven headlessly: sliders move the 3-D arm, its tool frame and the readout
in place; the manipulability readout sees the wrist singularity."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from ikcourse.spatial import SpatialArm, puma560
from ikcourse.artists3d import SpatialArmArtist, setup_axes3d
from ikcourse.widgets.spatial import SpatialExplorer

from widgetkit import assert_blitted

ARM = puma560()


def _xyz(line):
    return np.array(line.get_data_3d()).T


def test_sliders_move_arm_frame_and_readout_in_place():
    ex = SpatialExplorer(q0=[0.0, 0.8, -0.5, 0.3, 0.6, 0.2])
    fig, ax = ex.figure, ex.ax
    artists = list(ex.arm_artist.artists)
    n_lines = len(ax.lines)
    before = ex.readout.value
    q = np.radians([30.0, 45.0, -60.0, 20.0, 50.0, -10.0])
    for s, v in zip(ex.sliders, np.degrees(q)):
        s.value = float(v)
    np.testing.assert_allclose(ex.q, q, atol=1e-12)
    T = ARM.fk(q)
    np.testing.assert_allclose(_xyz(ex.arm_artist.links), ARM.skeleton(q), atol=1e-12)
    np.testing.assert_allclose(_xyz(ex.arm_artist.joints), ARM.joint_positions(q)[:-1], atol=1e-12)
    L = ex.arm_artist.frame_length
    for k, line in enumerate(ex.arm_artist.frame):        # x, y, z axes of the tool frame
        np.testing.assert_allclose(_xyz(line), [T[:3, 3], T[:3, 3] + L * T[:3, k]], atol=1e-12)
    p = T[:3, 3]
    assert f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})" in ex.readout.value and ex.readout.value != before
    w = abs(np.linalg.det(ARM.jacobian(q)))
    assert ex.manipulability == pytest.approx(w, rel=1e-9)
    assert f"{w:.2e}" in ex.readout.value and "wrist singular" not in ex.readout.value
    assert ex.figure is fig and len(ax.lines) == n_lines and ex.arm_artist.artists == artists
    fig.canvas.draw()


def test_wrist_singularity_shows_in_the_readout():
    ex = SpatialExplorer(q0=[0.0, 0.8, -0.5, 0.3, 0.6, 0.2])
    assert ex.sigma_min > 1e-2
    ex.sliders[4].value = 0.0
    assert ex.sigma_min < 1e-12 and ex.manipulability < 1e-12
    assert "wrist singular" in ex.readout.value
    ex.set_q([0.0, 0.8, -0.5, 0.3, 0.6, 0.2])
    assert "wrist singular" not in ex.readout.value
    assert [s.value for s in ex.sliders] == pytest.approx(np.degrees([0.0, 0.8, -0.5, 0.3, 0.6, 0.2]))
    assert "application/vnd.jupyter.widget-view+json" in ex._repr_mimebundle_()


def test_artist_on_static_axes_and_bad_input():
    ax = Figure().add_subplot(projection="3d")
    setup_axes3d(ax, ARM)
    art = SpatialArmArtist(ax, ARM, np.zeros(6), frame_length=0.1)
    art.set_visible(False)
    assert not any(a.get_visible() for a in art.artists)
    with pytest.raises(ValueError, match="arm"):
        SpatialArmArtist(ax, [1.0], np.zeros(6))
    with pytest.raises(ValueError, match="q"):
        art.update(np.zeros((2, 6)))
    with pytest.raises(ValueError, match="frame_length"):
        SpatialArmArtist(ax, ARM, np.zeros(6), frame_length=-1.0)
    with pytest.raises(ValueError, match="arm"):
        SpatialExplorer("puma")
    with pytest.raises(ValueError, match="q0"):
        SpatialExplorer(q0=np.zeros(5))
    two = SpatialExplorer(SpatialArm([0.0, 0.0], [1.0, 1.0], [0.0, 0.0]))
    assert len(two.sliders) == 2 and two.ax.get_title() == "2-joint arm"


def test_slider_moves_are_blitted_after_the_first_draw():
    ex = SpatialExplorer(q0=[0.0, 0.8, -0.5, 0.3, 0.6, 0.2])
    assert_blitted(ex.figure, lambda: setattr(ex.sliders[1], "value", 10.0), "a θ2 move")
    assert ex._background is not None
