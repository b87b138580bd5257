"""The ‖F‖ landscape and the plotting helpers."""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ikcourse import PlanarArm
from ikcourse.landscape import residual_landscape
from ikcourse.plotting import ArmArtist, draw_workspace, plot_landscape, setup_workspace_axes


def test_landscape_matches_pointwise_residuals_and_finds_both_solutions():
    arm = PlanarArm([2.0, 1.0])
    q_true = np.radians([30.0, 60.0])
    target = arm.fk(q_true)
    land = residual_landscape(arm, target, resolution=361, span=(-np.pi, np.pi))
    rng = np.random.default_rng(0)
    for a, b in rng.integers(0, 361, (20, 2)):
        q = np.array([land.theta_i[b], land.theta_j[a]])
        assert land.norm[a, b] == pytest.approx(np.linalg.norm(arm.fk(q) - target), abs=1e-12)
    # the grid (1° spacing) contains (30°, 60°) exactly, and the mirror solution lies in another well
    low = land.minima(0.05)
    assert np.any(np.all(np.isclose(low, q_true, atol=1e-9), axis=1))
    assert np.any(low[:, 1] < 0) and np.any(low[:, 1] > 0)


def test_landscape_with_fixed_joints_and_pose_target():
    arm = PlanarArm([2.0, 1.0, 1.0])
    land = residual_landscape(arm, [0.5, 3.0, 2 * np.pi / 3], resolution=50, joints=(0, 2),
                              q_fixed=[0.0, 0.7, 0.0])
    assert land.norm.shape == (50, 50) and land.joints == (0, 2)
    assert np.all(land.norm >= 0)


@pytest.mark.parametrize("kwargs, match", [
    (dict(resolution=1), "resolution"), (dict(joints=(0, 0)), "joints"), (dict(joints=(0, 5)), "joints"),
    (dict(span=(1.0, -1.0)), "span"), (dict(q_fixed=[0.0]), "q_fixed"),
])
def test_landscape_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        residual_landscape(PlanarArm([1.0, 1.0]), [1.0, 0.0], **kwargs)


def test_landscape_rejects_bad_target_and_arm():
    with pytest.raises(ValueError, match="target"):
        residual_landscape(PlanarArm([1.0, 1.0]), [[1.0, 0.0]])
    with pytest.raises(ValueError, match="arm"):
        residual_landscape([1.0, 1.0], [1.0, 0.0])


def test_arm_artist_updates_in_place():
    fig = Figure()
    ax = fig.add_subplot()
    arm = PlanarArm([2.0, 1.0, 1.0])
    art = ArmArtist(ax, arm, np.zeros(3))
    before = list(ax.lines)
    art.update([np.pi / 2, 0.0, -np.pi / 2])
    assert list(ax.lines) == before                      # same artists, no new ones
    np.testing.assert_allclose(art.links.get_xydata(), arm.joint_positions([np.pi / 2, 0, -np.pi / 2]),
                               atol=1e-12)
    np.testing.assert_allclose(art.tip.get_xydata()[0], [1.0, 3.0], atol=1e-12)
    art.set_visible(False)
    assert not any(a.get_visible() for a in art.artists)


def test_workspace_and_landscape_drawing():
    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    arm = PlanarArm([1.0, 1.0])
    setup_workspace_axes(ax1, arm)
    patch = draw_workspace(ax1, arm)
    assert patch.r == 2.0 and patch.width == 2.0         # L1 = L2: a full disc
    im = plot_landscape(ax2, residual_landscape(arm, [1.0, 1.0], 20), degrees=True)
    assert im.get_extent() == pytest.approx([-180, 180, -180, 180])
    fig.canvas.draw()


def _landscape_figure(stage):
    """A figure like notebook 06's: plot_landscape (or the same imshow at ``stage``) and a path."""
    land = residual_landscape(PlanarArm([2.0, 1.0]), [1.0, 2.0], 120)
    fig = Figure(figsize=(6, 3))
    ax = fig.add_subplot()
    if stage is None:
        plot_landscape(ax, land, degrees=True)
    else:
        ax.imshow(land.norm, origin="lower", extent=land.extent, cmap="viridis", aspect="auto",
                  interpolation="nearest", interpolation_stage=stage)
    ax.plot([-1, 0, 1], [1, 0, -1], ".-", color="white")
    return fig


def test_landscape_resampled_before_the_colour_map_has_matplotlibs_default_pixels():
    # plot_landscape resamples ‖F‖ and then looks colours up (interpolation_stage="data", less
    # memory); with nearest-neighbour resampling the pixels equal the default RGBA-stage drawing
    images = []
    for stage in ("data", "rgba"):
        canvas = FigureCanvasAgg(_landscape_figure(stage))
        canvas.figure.set_dpi(150)          # as stored: the map is upsampled (< 3x, so matplotlib's default is RGBA)
        canvas.draw()
        images.append(np.asarray(canvas.buffer_rgba()).copy())
    np.testing.assert_array_equal(images[0], images[1])
    assert _landscape_figure(None).axes[0].images[0].get_interpolation_stage() == "data"


def test_inline_png_is_matplotlibs_png_palettized_byte_for_byte():
    # _png_at_dpi palettizes the renderer's RGBA directly; the stored bytes must equal those of
    # the former route (matplotlib's PNG, decoded, converted to RGB, palettized the same way)
    import io
    from PIL import Image
    from ikcourse.plotting import _png_at_dpi
    fig = _landscape_figure(None)
    fig.axes[0].set_title("a title, so the tight crop has text at its edge")
    data, meta = _png_at_dpi(fig, 150)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=150, bbox_inches="tight")
    rgb = Image.open(io.BytesIO(buf.getvalue())).convert("RGB")
    palette = rgb.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    reference = io.BytesIO()
    palette.save(reference, format="PNG", optimize=True)
    assert data == reference.getvalue()
    assert (meta["width"], meta["height"]) == tuple(round(v * 100 / 150) for v in rgb.size)
