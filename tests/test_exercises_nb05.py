"""Notebook 05's checks: reference solutions pass, wrong answers get specific hints, garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb05
from ikcourse.singularity import right_inverse

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [[1.0, "x"]], True]
CHECKS = [nb05.check_rank_example1, nb05.check_singular_configurations, nb05.check_min_norm_rates,
          nb05.check_isotropic_angle]


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
def test_placeholder_and_garbage(check):
    assert check(...).status == "not attempted"
    for answer in GARBAGE:
        result = check(answer)
        assert isinstance(result, CheckResult) and result.status == "incorrect", (answer, result)


def test_rank_example1():
    assert nb05.check_rank_example1(1).correct
    assert "zeros" in nb05.check_rank_example1(2).message
    assert "rank 0" in nb05.check_rank_example1(0).message
    assert "at most 2" in nb05.check_rank_example1(3).message
    assert "whole number" in nb05.check_rank_example1(1.5).message


def test_singular_configurations():
    pi = np.pi
    assert nb05.check_singular_configurations([(0, 0), (0, pi), (pi, 0), (pi, pi)]).correct
    # equivalent angles and 4-decimal pi are fine, duplicates do not hurt
    assert nb05.check_singular_configurations([(2 * pi, 0), (0, -pi), (-pi, 0), (3.1416, 3.1416), (0, 0)]).correct
    missing = nb05.check_singular_configurations([(0, 0), (0, 2 * pi), (pi, 0)])
    assert missing.status == "incorrect" and "2 distinct" in missing.message and "folded" in missing.message
    wrong = nb05.check_singular_configurations([(0, 0), (pi / 2, 0)])
    assert wrong.status == "incorrect" and "one line" in wrong.message and "1.5708" in wrong.message
    degrees = nb05.check_singular_configurations([(0, 0), (180, 0)])
    assert "radians" in degrees.message
    assert "pairs" in nb05.check_singular_configurations([0.0, 0.0]).message


def test_min_norm_rates():
    J = nb05.ARM3.jacobian(nb05.MIN_NORM_Q)
    xdot = np.array(nb05.MIN_NORM_XDOT)
    best = right_inverse(J) @ xdot
    assert nb05.check_min_norm_rates(best).correct
    null = np.linalg.svd(J)[2][-1]
    longer = nb05.check_min_norm_rates(best + 0.5 * null)
    assert longer.status == "incorrect" and "null-space" in longer.message
    missed = nb05.check_min_norm_rates(J.T @ xdot)             # the transpose is not the inverse
    assert missed.status == "incorrect" and "right inverse" in missed.message
    assert "3 numbers" in nb05.check_min_norm_rates([1.0, 2.0]).message


def test_isotropic_angle():
    assert nb05.check_isotropic_angle(3 * np.pi / 4).correct
    assert nb05.check_isotropic_angle(-3 * np.pi / 4).correct
    assert nb05.check_isotropic_angle(np.radians(135.0)).correct
    wrong = nb05.check_isotropic_angle(np.pi / 2)                # maximal manipulability, not isotropic
    assert wrong.status == "incorrect" and "condition number" in wrong.message
    assert "radians" in nb05.check_isotropic_angle(135.0).message
