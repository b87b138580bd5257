"""Notebook 02's checks: reference solutions pass, wrong answers get specific hints, garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb02
from ikcourse.geometric import lecture_two_link_ik, three_link_pose_ik, two_link_ik

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0], []]


def hand_solution():
    """The reference solution of exercise 1, written out with the lecture's formulas and atan2."""
    (L1, L2), (x, y) = nb02.HAND_ARM.lengths, nb02.HAND_TARGET
    P2 = x ** 2 + y ** 2
    alpha = np.arccos((L1 ** 2 + L2 ** 2 - P2) / (2 * L1 * L2))
    beta = np.arccos((L1 ** 2 + P2 - L2 ** 2) / (2 * L1 * np.sqrt(P2)))
    gamma = np.arctan2(y, x)
    return (gamma - beta, np.pi - alpha)


def test_exercise_1_lecture_branch():
    assert nb02.check_lecture_branch(hand_solution()).correct
    assert nb02.check_lecture_branch(two_link_ik(2.0, 1.0, nb02.HAND_TARGET)[0]).correct
    assert nb02.check_lecture_branch(np.array(hand_solution()) + [2 * np.pi, 0.0]).correct
    mirror = nb02.check_lecture_branch(two_link_ik(2.0, 1.0, nb02.HAND_TARGET)[1])
    assert mirror.status == "incorrect" and "branch 1" in mirror.message
    tan = nb02.check_lecture_branch(lecture_two_link_ik(2.0, 1.0, nb02.HAND_TARGET))
    assert tan.status == "incorrect" and "arctan2" in tan.message
    deg = nb02.check_lecture_branch(np.degrees(hand_solution()))
    assert deg.status == "incorrect" and "degrees" in deg.message
    other = nb02.check_lecture_branch((0.1, 0.2))
    assert other.status == "incorrect" and "law of cosines" in other.message


def test_exercise_2_coinciding_target():
    for t in [(3.0, 0.0), (0.0, -1.0), (3 * np.cos(1.0), 3 * np.sin(1.0)), (0.6, 0.8)]:
        assert nb02.check_coinciding_target(t).correct, t
    assert "outer" in nb02.check_coinciding_target((0.0, 3.0)).message
    assert "inner" in nb02.check_coinciding_target((-1.0, 0.0)).message
    inside = nb02.check_coinciding_target((2.0, 0.0))
    assert inside.status == "incorrect" and "strictly inside" in inside.message
    outside = nb02.check_coinciding_target((4.0, 0.0))
    assert outside.status == "incorrect" and "no branch reaches" in outside.message
    assert not nb02.check_coinciding_target((0.0, 0.0))          # the base: inside the hole


def test_exercise_3_pose_angles():
    (x, y, phi), (L1, L2, L3) = nb02.POSE_TARGET, nb02.POSE_ARM.lengths
    wrist = (x - L3 * np.cos(phi), y - L3 * np.sin(phi))
    for q12 in two_link_ik(L1, L2, wrist):
        assert nb02.check_pose_angles([*q12, phi - q12.sum()]).correct
    assert nb02.check_pose_angles(three_link_pose_ik(2.0, 1.0, 1.0, nb02.POSE_TARGET)[1]).correct
    # tip right, tool angle wrong: a 3-link arm reaches (0.5, 3) in many ways
    q_pos = three_link_pose_ik(2.0, 1.0, 1.0, [x, y, phi + 0.5])[0]
    wrong_phi = nb02.check_pose_angles(q_pos)
    assert wrong_phi.status == "incorrect" and "θ3 = φ − θ1 − θ2" in wrong_phi.message
    far = nb02.check_pose_angles((np.pi / 3, np.pi / 6, np.pi / 6))    # the lecture's start
    assert far.status == "incorrect" and "wrist" in far.message


def test_self_check_quadrants():
    assert nb02.check_tan_quadrants({2, 3}).correct
    assert nb02.check_tan_quadrants([3, 2]).correct
    assert "x > 0" in nb02.check_tan_quadrants({1, 2, 3}).message
    assert "x < 0" in nb02.check_tan_quadrants({2}).message
    assert "1 to 4" in nb02.check_tan_quadrants({5}).message
    assert not nb02.check_tan_quadrants(2.5)


@pytest.mark.parametrize("answer", GARBAGE)
def test_checks_never_raise(answer):
    for check in (nb02.check_lecture_branch, nb02.check_coinciding_target, nb02.check_pose_angles,
                  nb02.check_tan_quadrants):
        result = check(answer)
        assert isinstance(result, CheckResult)
        assert result.status in ("incorrect", "not attempted")
    for check in (nb02.check_lecture_branch, nb02.check_coinciding_target, nb02.check_pose_angles,
                  nb02.check_tan_quadrants):
        assert check(...).status == "not attempted"
