"""The trajectory scrubber, driven headlessly: the slider moves the arm and the trace in place."""

import numpy as np
import pytest

from ikcourse import PlanarArm
from ikcourse.trajectory import circle_path, follow, sample_times, time_scaling
from ikcourse.widgets.trajectory import TrajectoryScrubber

ARM = PlanarArm([2.0, 1.0, 1.0])


def run():
    q0 = np.array([0.3, 1.2, 0.8])
    t = sample_times(2.0, 50)
    return follow(ARM, circle_path(ARM.fk(q0) - [0.5, 0.0], 0.5, time_scaling(t, 2.0)[0]), q0, t, law="pinv")


def test_slider_moves_arm_trace_and_readout_in_place():
    res = run()
    sc = TrajectoryScrubber(ARM, res)
    n_lines, links = len(sc.ax.lines), sc.arm_artist.links
    assert sc.trace.get_xydata().shape == (1, 2) and "—" in sc.readout.value
    sc.slider.value = 30
    np.testing.assert_allclose(sc.arm_artist.links.get_xydata(), ARM.joint_positions(res.q[30]))
    np.testing.assert_allclose(sc.trace.get_xydata(), res.tip[:31])
    assert f"t = {res.t[30]:.3f} s" in sc.readout.value and f"{res.error[30]:.2e}" in sc.readout.value
    assert f"{res.qdot[29][0]:+.2f}" in sc.readout.value
    sc.slider.value = 999                      # clamped to the last step
    assert sc.slider.value == 50
    np.testing.assert_allclose(sc.arm_artist.tip.get_xydata()[0], res.tip[-1])
    assert len(sc.ax.lines) == n_lines and sc.arm_artist.links is links
    sc.figure.canvas.draw()


def test_bad_arguments():
    res = run()
    with pytest.raises(ValueError, match="arm"):
        TrajectoryScrubber(PlanarArm([1.0, 1.0]), res)
    with pytest.raises(ValueError, match="result"):
        TrajectoryScrubber(ARM, "not a result")
