"""Default timing limits from the demonstrations' own motion.

Synthesised motion should move like the demos: the default speed and acceleration
limits are a high percentile of the finite-difference speeds and accelerations of the
recorded trajectories (sampled at the dataset's fps). Explicit limits override them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError
from rrs.core.timing import CartesianLimits, JointLimitsVA


def _diffs(trajs: Sequence[NDArray[np.float64]], fps: float, order: int) -> NDArray[np.float64]:
    if not fps > 0:
        raise ConfigError(f"fps must be positive, got {fps}")
    parts = [np.diff(np.asarray(t, dtype=float), n=order, axis=0) * fps**order for t in trajs
             if len(t) > order]  # fmt: skip
    if not parts:
        raise ConfigError(f"need a trajectory with more than {order} samples for the limits")
    return np.concatenate(parts, axis=0)


def cartesian_limits_from_demos(
    positions: Sequence[NDArray[np.float64]], fps: float, *, percentile: float = 99.0
) -> CartesianLimits:
    """Speed and acceleration norm limits from EE position trajectories.

    Args:
        positions: EE position trajectories, each shape (T_i, 3), m.
        fps: Their sampling rate, Hz.
        percentile: Percentile (0-100] of the speed and acceleration norms.

    Returns:
        The limits, m/s and m/s^2 (floored at 1e-3 so a still demo stays valid).
    """
    v = np.linalg.norm(_diffs(positions, fps, 1), axis=1)
    a = np.linalg.norm(_diffs(positions, fps, 2), axis=1)
    return CartesianLimits(
        speed=max(float(np.percentile(v, percentile)), 1e-3),
        acceleration=max(float(np.percentile(a, percentile)), 1e-3),
    )


def joint_limits_from_demos(
    joints: Sequence[NDArray[np.float64]],
    fps: float,
    *,
    robot: JointLimitsVA,
    percentile: float = 99.0,
    floor: float = 0.1,
) -> JointLimitsVA:
    """Per-joint velocity and acceleration limits from joint trajectories.

    Args:
        joints: Joint trajectories, each shape (T_i, n), rad.
        fps: Their sampling rate, Hz.
        robot: The robot's own limits; the result never exceeds them.
        percentile: Percentile (0-100] of each joint's |velocity| and |acceleration|.
        floor: Smallest result as a fraction of the robot's limit, so a joint the demos
            barely move still gets a usable limit.
    """
    v = np.percentile(np.abs(_diffs(joints, fps, 1)), percentile, axis=0)
    a = np.percentile(np.abs(_diffs(joints, fps, 2)), percentile, axis=0)
    rv, ra = np.asarray(robot.velocity, float), np.asarray(robot.acceleration, float)
    if v.shape != rv.shape:
        raise ConfigError(f"joint trajectories have {v.shape[0]} joints, robot {rv.shape[0]}")
    return JointLimitsVA(np.clip(v, floor * rv, rv), np.clip(a, floor * ra, ra))
