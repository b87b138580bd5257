"""The velocity-ellipse explorer, driven headlessly: sliders move the arm, the ellipse collapses in place."""

import numpy as np
import pytest

from ikcourse import PlanarArm
from ikcourse.singularity import velocity_ellipse
from ikcourse.widgets.ellipse import EllipseExplorer


def _extent(ex, direction):
    """Half-width of the drawn ellipse along a unit direction, around the tip."""
    pts = ex.ellipse.get_xy() - ex.arm.fk(ex.q)
    return float(np.abs(pts @ direction).max())


def test_sliders_move_arm_and_ellipse_in_place_and_it_collapses_when_straight():
    arm = PlanarArm([2.0, 1.0])
    ex = EllipseExplorer(arm, q0=np.radians([20.0, 90.0]), scale=0.3)
    patch, major, minor, links = ex.ellipse, ex.major, ex.minor, ex.arm_artist.links
    n_lines, n_patches = len(ex.ax.lines), len(ex.ax.patches)
    along = lambda: np.array([np.cos(ex.q.sum()), np.sin(ex.q.sum())])  # noqa: E731  (last link)
    e = velocity_ellipse(arm.jacobian(ex.q))
    assert _extent(ex, e.directions[:, 1]) == pytest.approx(0.3 * e.axes[1], rel=1e-3)
    assert "not singular" in ex.readout.value

    widths = []
    for t2 in (60.0, 30.0, 10.0, 2.0, 0.0):
        ex.sliders[1].value = t2
        np.testing.assert_allclose(ex.arm_artist.tip.get_xydata()[0], arm.fk(ex.q), atol=1e-12)
        widths.append(_extent(ex, along()))
        s2 = velocity_ellipse(arm.jacobian(ex.q)).axes[1]
        minor_len = np.linalg.norm(np.diff(minor.get_xydata(), axis=0))
        assert minor_len == pytest.approx(2 * 0.3 * s2, abs=1e-12)        # the full minor axis
    assert all(a > b for a, b in zip(widths, widths[1:]))     # shrinks monotonically
    assert widths[-1] < 1e-12                                  # a line: no velocity along the arm
    assert "singular</b>" in ex.readout.value and "condition number = ∞" in ex.readout.value
    assert "σ2 = 0.000" in ex.readout.value and "w = 0.000" in ex.readout.value
    # same artists, nothing added
    assert (ex.ellipse, ex.major, ex.minor, ex.arm_artist.links) == (patch, major, minor, links)
    assert len(ex.ax.lines) == n_lines and len(ex.ax.patches) == n_patches
    ex.figure.canvas.draw()


def test_readout_numbers_and_set_q():
    ex = EllipseExplorer(PlanarArm([2.0, 1.0]), q0=[0.0, 0.0])
    ex.set_q([0.3, np.pi / 2])
    assert [s.value for s in ex.sliders] == pytest.approx([np.degrees(0.3), 90.0])
    assert "w = 2.000" in ex.readout.value                    # L1 L2 sin 90°
    assert "σ1 = 2.288" in ex.readout.value and "σ2 = 0.874" in ex.readout.value
    assert "condition number = 2.6" in ex.readout.value
    assert "application/vnd.jupyter.widget-view+json" in ex._repr_mimebundle_()


def test_three_link_arm_and_folded_configuration():
    ex = EllipseExplorer(PlanarArm([2.0, 1.0, 1.0]))
    assert len(ex.sliders) == 3 and "not singular" in ex.readout.value
    ex.set_q([0.5, np.pi, 0.0])                                # folded: collinear links
    assert "singular</b>" in ex.readout.value
    assert ex.axes[1] < 1e-12


def test_explorer_rejects_bad_input():
    with pytest.raises(ValueError, match="arm"):
        EllipseExplorer([1.0, 1.0])
    with pytest.raises(ValueError, match="q0"):
        EllipseExplorer(PlanarArm([1.0, 1.0]), q0=[0.0])
    with pytest.raises(ValueError, match="scale"):
        EllipseExplorer(PlanarArm([1.0, 1.0]), scale=-1.0)
