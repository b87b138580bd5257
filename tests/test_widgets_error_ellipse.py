"""The error-ellipse explorer, driven headlessly: sliders redraw the cloud and the ellipse in place."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from ikcourse import PlanarArm
from ikcourse.joint_errors import ellipse_points, mahalanobis_sq, tip_covariance
from ikcourse.artists import ErrorCloud
from ikcourse.widgets.error_ellipse import ErrorEllipseExplorer

from widgetkit import watch_full_draws

ARM = PlanarArm([2.0, 1.0, 1.0])


def test_sliders_redraw_cloud_and_ellipse_in_place():
    ex = ErrorEllipseExplorer(ARM, np.radians([60.0, 30.0, 30.0]), sigma_deg=1.0, size=300)
    cloud_line, ellipse_line = ex.cloud.cloud_artists[1], ex.cloud.ellipse_artists[1]
    n_lines = (len(ex.ax.lines), len(ex.ax_zoom.lines))
    before = cloud_line.get_xydata().copy()

    ex.sigma_slider.value = 3.0
    for s, v in zip(ex.angle_sliders, [20.0, 50.0, -40.0]):
        s.value = v
    q = np.radians([20.0, 50.0, -40.0])
    sigma = np.radians(3.0)
    np.testing.assert_allclose(ex.cloud.sigma, sigma)
    # the ellipse drawn is J Σ Jᵀ at the new configuration, around the new tip
    cov = tip_covariance(ARM, q, sigma)
    np.testing.assert_allclose(ex.cloud.cov, cov, atol=1e-15)
    np.testing.assert_allclose(ellipse_line.get_xydata(), ellipse_points(ARM.fk(q), cov, 2.0, num=120), atol=1e-12)
    # the cloud is FK of the new configuration plus errors, and it moved
    cloud = cloud_line.get_xydata()
    assert cloud.shape == (300, 2) and not np.allclose(cloud, before)
    np.testing.assert_allclose(cloud.mean(axis=0), ARM.fk(q), atol=3 * 3 * sigma * 4 / np.sqrt(300))
    frac = np.mean(mahalanobis_sq(cloud, ARM.fk(q), cov) <= 4.0)
    assert ex.cloud.inside == pytest.approx(frac)
    assert f"{100 * frac:.1f} %" in ex.readout.value
    # the zoomed view holds the cloud
    (x0, x1), (y0, y1) = ex.ax_zoom.get_xlim(), ex.ax_zoom.get_ylim()
    assert x0 < cloud[:, 0].min() and cloud[:, 0].max() < x1 and y0 < cloud[:, 1].min() and cloud[:, 1].max() < y1
    np.testing.assert_allclose(ex.arm_artist.tip.get_xydata()[0], ARM.fk(q), atol=1e-12)
    # same artists, nothing added
    assert ex.cloud.cloud_artists[1] is cloud_line and (len(ex.ax.lines), len(ex.ax_zoom.lines)) == n_lines
    ex.figure.canvas.draw()


def test_same_seed_means_the_cloud_scales_smoothly_with_sigma():
    ex = ErrorEllipseExplorer(ARM, np.radians([60.0, 30.0, 30.0]), sigma_deg=1.0)
    dq = ex.cloud.samples.dq.copy()
    ex.sigma_slider.value = 0.5
    np.testing.assert_allclose(ex.cloud.samples.dq, dq / 2, rtol=1e-12, atol=1e-18)   # the same draws, scaled
    np.testing.assert_allclose(ex.cloud.tips, ex.cloud.samples.tip)


def test_singular_configuration_is_reported():
    ex = ErrorEllipseExplorer(ARM, np.radians([60.0, 30.0, 30.0]))
    assert not ex.cloud.degenerate and "inside the ellipse" in ex.readout.value
    ex.set_q([0.0, 0.0, 0.0])
    assert ex.cloud.degenerate and ex.cloud.inside is None
    assert "singular" in ex.readout.value and "segment" in ex.readout.value
    assert [s.value for s in ex.angle_sliders] == [0.0, 0.0, 0.0]
    assert "application/vnd.jupyter.widget-view+json" in ex._repr_mimebundle_()


def test_error_cloud_on_several_axes_and_bad_input():
    fig = Figure()
    axes = fig.subplots(1, 2)
    cloud = ErrorCloud(axes, ARM, [0.3, 0.6, 0.9], 0.01, size=50, seed=1)
    assert len(cloud.cloud_artists) == 2
    np.testing.assert_array_equal(cloud.cloud_artists[0].get_xydata(), cloud.cloud_artists[1].get_xydata())
    with pytest.raises(ValueError, match="sigma"):
        cloud.update([0.0, 0.0, 0.0], -0.1)
    with pytest.raises(ValueError, match="arm"):
        ErrorEllipseExplorer([1.0, 1.0])
    with pytest.raises(ValueError, match="q0"):
        ErrorEllipseExplorer(ARM, q0=[0.0, 0.0])
    with pytest.raises(ValueError, match="sigma_deg"):
        ErrorEllipseExplorer(ARM, sigma_deg=45.0)


def test_ordinary_slider_moves_are_blitted_and_the_zoom_is_kept():
    ex = ErrorEllipseExplorer(ARM, np.radians([60.0, 30.0, 30.0]), sigma_deg=2.0)
    full = watch_full_draws(ex.figure)
    assert len(full) == 1 and ex._background is not None
    limits = (ex.ax_zoom.get_xlim(), ex.ax_zoom.get_ylim())
    canvas = ex.figure.canvas
    for control, value in ((ex.angle_sliders[0], 61.0), (ex.angle_sliders[2], 31.0), (ex.sigma_slider, 2.1)):
        before = np.asarray(canvas.buffer_rgba()).copy()
        control.value = value
        assert len(full) == 1, f"moving {control.description} caused a full redraw"
        assert not np.array_equal(before, np.asarray(canvas.buffer_rgba()))   # the cloud moved on screen
    assert (ex.ax_zoom.get_xlim(), ex.ax_zoom.get_ylim()) == limits and ex.zoom_changes == 1


def test_the_zoom_follows_when_the_cloud_leaves_or_shrinks():
    ex = ErrorEllipseExplorer(ARM, np.radians([60.0, 30.0, 30.0]), sigma_deg=2.0)
    full = watch_full_draws(ex.figure)
    ex.angle_sliders[0].value = 120.0                   # the tip moves far: new limits, one full draw
    assert ex.zoom_changes == 2 and len(full) == 2
    ex.sigma_slider.value = 0.2                         # a tenth of the cloud: zoomed in again
    assert ex.zoom_changes == 3 and len(full) == 3
    cloud = ex.cloud.cloud_artists[1].get_xydata()
    (x0, x1), (y0, y1) = ex.ax_zoom.get_xlim(), ex.ax_zoom.get_ylim()
    assert x0 < cloud[:, 0].min() and cloud[:, 0].max() < x1 and y0 < cloud[:, 1].min() and cloud[:, 1].max() < y1
    assert (cloud[:, 0].max() - cloud[:, 0].min()) > 0.25 * (x1 - x0)     # and it fills a good part of it
