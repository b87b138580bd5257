"""Notebook 09's checks: the reference solutions pass, wrong answers get specific hints,
garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb09
from ikcourse.spatial import dh_transform

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), np.zeros((3, 3))]


@pytest.mark.parametrize("answer", GARBAGE)
def test_checks_never_raise(answer):
    for check in (nb09.check_branch_count, nb09.check_wrist_flip, nb09.check_singular_configuration,
                  nb09.check_link_transform):
        result = check(answer)
        assert isinstance(result, CheckResult) and result.status == "incorrect"
        assert check(...).status == "not attempted"


def test_branch_count():
    assert nb09.check_branch_count(8).correct
    assert "general" in nb09.check_branch_count(16).message
    assert "three" in nb09.check_branch_count(4).message
    assert not nb09.check_branch_count(8.5) and not nb09.check_branch_count(True)


def test_wrist_flip_accepts_every_other_branch_and_rejects_the_given_one():
    q = np.array(nb09.FLIP_Q)
    flip = q + [0, 0, 0, np.pi, 0, np.pi]
    flip[4] = -q[4]
    assert nb09.check_wrist_flip(flip).correct
    assert nb09.check_wrist_flip(flip + 2 * np.pi).correct
    from ikcourse.spatial import puma_closed_form
    others = puma_closed_form(nb09.ARM, nb09.FLIP_POSE)
    assert sum(nb09.check_wrist_flip(o).correct for o in others) == 7   # all but FLIP_Q itself
    assert "FLIP_Q itself" in nb09.check_wrist_flip(q + [2 * np.pi, 0, 0, 0, 0, 0]).message
    wrong = q + [0, 0, 0, np.pi, 0, np.pi]                   # forgot to flip θ5
    assert "sign of θ5" in nb09.check_wrist_flip(wrong).message


def test_singular_configuration():
    beta = np.arctan2(nb09.ARM.d[3], nb09.ARM.a[2])
    for t3 in (-beta, np.pi - beta):                         # stretched and folded elbow
        assert nb09.check_singular_configuration([0.2, 0.5, t3, 0.3, np.pi / 3, 0.1]).correct
    assert "θ5 must be" in nb09.check_singular_configuration([0, 0, 0, 0, 0, 0]).message
    assert "elbow" in nb09.check_singular_configuration([0.2, 0.5, 0.4, 0.3, np.pi / 3, 0.1]).message


def test_link_transform():
    theta, d, a, alpha = nb09.LINK_ROW
    c, s, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    by_hand = [[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s], [0, sa, ca, d], [0, 0, 0, 1]]
    assert nb09.check_link_transform(by_hand).correct
    wrong_order = dh_transform(0, 0, 0, alpha) @ dh_transform(theta, d, a, 0)
    assert "order matters" in nb09.check_link_transform(wrong_order).message
    assert "last column" in nb09.check_link_transform(np.eye(4)).message
