"""Default limits from the demonstrations."""

from __future__ import annotations

import numpy as np
import pytest

from rrs.core.limits import cartesian_limits_from_demos, joint_limits_from_demos
from rrs.core.timing import JointLimitsVA


def test_cartesian_percentiles_of_known_motion() -> None:
    fps = 20.0
    slow = np.linspace([0, 0, 0], [0.1, 0, 0], 21)  # 0.1 m in 1 s: 0.1 m/s
    fast = np.linspace([0, 0, 0], [0, 0.4, 0], 21)  # 0.4 m/s
    lim = cartesian_limits_from_demos([slow, fast], fps, percentile=50.0)
    assert lim.speed == pytest.approx(0.25)
    assert cartesian_limits_from_demos([slow, fast], fps, percentile=100.0).speed == (
        pytest.approx(0.4)
    )
    # constant speed: no acceleration, floored to keep the limits valid
    assert lim.acceleration == pytest.approx(1e-3)


def test_joint_limits_clip_to_floor_and_robot() -> None:
    t = np.arange(21)[:, None] / 20.0
    q = np.hstack([0.5 * t, 0.0 * t, 5.0 * t])  # 0.5, 0 and 5 rad/s
    robot = JointLimitsVA(np.array([2.0, 2.0, 2.0]), np.array([10.0, 10.0, 10.0]))
    lim = joint_limits_from_demos([q], 20.0, robot=robot)
    np.testing.assert_allclose(lim.velocity, [0.5, 0.2, 2.0])
    np.testing.assert_allclose(lim.acceleration, [1.0, 1.0, 1.0])
