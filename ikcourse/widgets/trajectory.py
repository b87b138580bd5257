"""The trajectory scrubber of notebook 08: a time slider moves the arm along a followed path."""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.trajectory import TrackingResult
from ikcourse.widgets.base import Explorer, make_figure


class TrajectoryScrubber(Explorer):
    """Scrub through a :class:`~ikcourse.trajectory.TrackingResult` with a time slider.

    The desired path is drawn once (dashed); the arm, the tip's trace up to the chosen time
    and the readout (time, tracking error, joint speeds) are updated in place.

    Parameters
    ----------
    arm : PlanarArm
        The arm that followed the path.
    result : TrackingResult
        What :func:`~ikcourse.trajectory.follow` returned for it.
    figsize : (float, float)

    Attributes
    ----------
    slider : ipywidgets.IntSlider
        The step index k (0 … K); setting ``.value`` moves the arm to ``result.q[k]``.
    play : ipywidgets.Play
        Steps the slider in the browser (linked to it on the front end).
    readout : ipywidgets.HTML
    arm_artist : ArmArtist
    trace : matplotlib.lines.Line2D
        The tip positions reached up to step k.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> from ikcourse.trajectory import follow, line_path, sample_times
    >>> arm = PlanarArm([1.0, 1.0])
    >>> t = sample_times(1.0, 20)
    >>> res = follow(arm, line_path([1.2, 0.5], [1.2, -0.5], t), [-0.02, 1.37], t, law="dls")
    >>> sc = TrajectoryScrubber(arm, res)
    >>> sc.slider.value = 20
    >>> sc.trace.get_xydata().shape
    (21, 2)
    """

    def __init__(self, arm: PlanarArm, result: TrackingResult, *,
                 figsize: tuple[float, float] = (5.0, 5.0)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        if not isinstance(result, TrackingResult):
            raise ValueError(f"result must be a TrackingResult from follow(), got {type(result).__name__}")
        if result.q.shape[-1] != arm.n:
            raise ValueError(f"result has {result.q.shape[-1]} joints but the arm has {arm.n}")
        self.arm, self.result = arm, result
        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot()
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm, label=None)
        d = result.desired
        ax.plot(d[:, 0], d[:, 1], "--", color=COLORS["target"], lw=1.5, label="desired path", zorder=2)
        self.arm_artist = ArmArtist(ax, arm, result.q[0])
        (self.trace,) = ax.plot([], [], "-", color=COLORS["tip"], lw=2.5, label="tip", zorder=4)
        self.animate(*self.arm_artist.artists, self.trace)
        ax.legend(loc="lower left", fontsize=8)
        ax.set_title(f"law {result.law!r}: drag the time slider")
        K = result.q.shape[0] - 1
        self.slider = widgets.IntSlider(value=0, min=0, max=K, step=1, description="step k",
                                        continuous_update=True, layout=widgets.Layout(width="360px"))
        self.play = widgets.Play(value=0, min=0, max=K, step=max(1, K // 100), interval=40)
        widgets.jslink((self.play, "value"), (self.slider, "value"))
        self.readout = widgets.HTML()
        self.slider.observe(lambda change: self.show(change["new"]), names="value")
        self.widget = widgets.VBox([self.figure.canvas, widgets.HBox([self.play, self.slider]),
                                    self.readout])
        self.show(0)

    def show(self, k: int) -> None:
        """Draw the arm at step ``k`` and update the readout."""
        r = self.result
        k = int(np.clip(k, 0, r.q.shape[0] - 1))
        self.arm_artist.update(r.q[k])
        tip = r.tip[: k + 1]
        self.trace.set_data(tip[:, 0], tip[:, 1])
        speed = "—" if k == 0 else ", ".join(f"{v:+.2f}" for v in r.qdot[k - 1])
        self.readout.value = (f"<tt>t = {r.t[k]:.3f} s &nbsp; tracking error {r.error[k]:.2e} &nbsp; "
                              f"θ̇ = ({speed}) rad/s</tt>")
        self.redraw()
