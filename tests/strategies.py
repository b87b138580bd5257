"""Hypothesis strategies shared by the property tests."""

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ikcourse import PlanarArm

lengths = st.floats(0.1, 5.0, allow_nan=False, allow_infinity=False)
angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False, allow_infinity=False)


@st.composite
def arms(draw, n_min: int = 1, n_max: int = 7):
    n = draw(st.integers(n_min, n_max))
    return PlanarArm(draw(st.lists(lengths, min_size=n, max_size=n)))


@st.composite
def arm_and_q(draw, n_min: int = 1, n_max: int = 7, batch: int = 0):
    arm = draw(arms(n_min, n_max))
    shape = (batch, arm.n) if batch else (arm.n,)
    return arm, draw(arrays(float, shape, elements=angles))


@st.composite
def scaled_arms(draw, n_min: int = 1, n_max: int = 7):
    """Planar arms of n_min..n_max links at a random scale 1e-3..1e3 (link ratios up to 50)."""
    n = draw(st.integers(n_min, n_max))
    scale = 10.0 ** draw(st.floats(-3.0, 3.0))
    return PlanarArm([scale * x for x in draw(st.lists(lengths, min_size=n, max_size=n))])
