"""The velocity explorer, driven headlessly: sliders move the arm and the arrows in place."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from ikcourse import PlanarArm
from ikcourse.artists import VelocityArrows
from ikcourse.widgets.velocity import VelocityExplorer


def _arrow_vectors(quiver):
    return np.column_stack([quiver.U, quiver.V])


def test_sliders_update_arrows_and_readout_in_place():
    arm = PlanarArm([2.0, 1.0, 1.0])
    ex = VelocityExplorer(arm, time_scale=0.5)
    columns, velocity, n_lines = ex.arrows.columns, ex.arrows.velocity, len(ex.ax.lines)
    n_collections = len(ex.ax.collections)
    # default: joint 1 at 0.5 rad/s, straight arm along x -> tip velocity (0, 2)
    np.testing.assert_allclose(ex.velocity, [0.0, 2.0], atol=1e-12)
    assert "(0.000, 2.000)" in ex.readout.value

    q, qdot = np.radians([30.0, -40.0, 70.0]), np.array([0.3, -0.7, 0.9])
    for s, v in zip(ex.angle_sliders, np.degrees(q)):
        s.value = v
    for s, v in zip(ex.rate_sliders, qdot):
        s.value = v
    J = arm.jacobian(q)
    expected = J @ qdot
    np.testing.assert_allclose(ex.velocity, expected, atol=1e-12)
    # the total arrow starts at the tip and shows time_scale seconds of motion
    np.testing.assert_allclose(velocity.get_offsets()[0], arm.fk(q), atol=1e-12)
    np.testing.assert_allclose(_arrow_vectors(velocity)[0], 0.5 * expected, atol=1e-12)
    # the per-joint arrows are the columns times the rates, head to tail, summing to the total
    parts = _arrow_vectors(columns)
    np.testing.assert_allclose(parts, 0.5 * (J * qdot).T, atol=1e-12)
    offsets = columns.get_offsets()
    np.testing.assert_allclose(offsets[1:], offsets[:-1] + parts[:-1], atol=1e-12)
    np.testing.assert_allclose(offsets[-1] + parts[-1], arm.fk(q) + 0.5 * expected, atol=1e-12)
    np.testing.assert_allclose(ex.arm_artist.tip.get_xydata()[0], arm.fk(q), atol=1e-12)
    assert f"({expected[0]:.3f}, {expected[1]:.3f})" in ex.readout.value
    # nothing was added: same artists
    assert ex.arrows.columns is columns and ex.arrows.velocity is velocity
    assert len(ex.ax.lines) == n_lines and len(ex.ax.collections) == n_collections
    ex.figure.canvas.draw()


def test_set_state_and_no_negative_zero_in_readout():
    ex = VelocityExplorer(PlanarArm([1.0, 1.0]))
    ex.set_state(q=[0.0, 0.0], qdot=[-1.0, 0.0])
    assert [s.value for s in ex.rate_sliders] == pytest.approx([-1.0, 0.0])
    np.testing.assert_allclose(ex.velocity, [0.0, -2.0], atol=1e-12)
    assert "-0.000" not in ex.readout.value
    assert "application/vnd.jupyter.widget-view+json" in ex._repr_mimebundle_()


def test_column_picture_starts_every_arrow_at_the_tip():
    arm = PlanarArm([2.0, 1.0, 1.0])
    q = np.radians([15.0, 75.0, 80.0])
    ax = Figure().add_subplot()
    arrows = VelocityArrows(ax, arm, q, np.ones(3), time_scale=1.0, total=False, head_to_tail=False)
    np.testing.assert_allclose(arrows.columns.get_offsets(), np.tile(arm.fk(q), (3, 1)), atol=1e-12)
    np.testing.assert_allclose(_arrow_vectors(arrows.columns), arm.jacobian(q).T, atol=1e-12)
    assert not arrows.velocity.get_visible()


def test_bad_input_names_the_argument():
    arm = PlanarArm([1.0, 1.0])
    with pytest.raises(ValueError, match="arm"):
        VelocityExplorer([1.0, 1.0])
    with pytest.raises(ValueError, match="q0"):
        VelocityExplorer(arm, q0=[0.0])
    with pytest.raises(ValueError, match="qdot0"):
        VelocityExplorer(arm, qdot0=[5.0, 0.0])
    with pytest.raises(ValueError, match="time_scale"):
        VelocityExplorer(arm, time_scale=-1.0)
    with pytest.raises(ValueError, match="qdot"):
        VelocityArrows(Figure().add_subplot(), arm, [0.0, 0.0], [np.inf, 0.0])
