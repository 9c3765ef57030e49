"""Retarget a reference interaction with joint-absolute actions.

The Cartesian approach of :mod:`rrs.retarget` (junction, Hermite or line, slerped
orientation at the waypoints) is turned into joint waypoints by IK
(:func:`rrs.joint_approach.joint_approach`) ending on the reference's recorded joints at
k*, timed by TOPP-RA under joint limits (end speed: the reference's joint speed at k*),
and sampled at the reference's fps. Actions are ``(q_{k+1}, gripper)`` along the approach,
then the reference's recorded actions from k* on, unchanged. EE poses are FK of the
timed joints.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.actions import joint_absolute_actions
from rrs.errors import ConfigError
from rrs.joint_approach import joint_approach
from rrs.limits import joint_limits_from_demos
from rrs.orientation import slerp
from rrs.retarget import approach_geometry, reference_speed
from rrs.retarget_types import (
    DEFAULT_RETARGET,
    ApproachState,
    Reference,
    RetargetConfig,
    RetargetResult,
    RetargetStatus,
)
from rrs.robot import RobotModel
from rrs.timing import JointLimitsVA, time_joint_path


def _start_speed(qd: NDArray[np.float64] | None, joints: NDArray[np.float64]) -> float:
    direction = joints[1] - joints[0]
    norm = float(np.linalg.norm(direction))
    if qd is None or norm < 1e-12:
        return 0.0
    return max(0.0, float(np.asarray(qd, dtype=float) @ direction) / norm)


def _fk_all(robot: RobotModel, joints: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    pos, rot = zip(*(robot.fk_se3(q) for q in joints), strict=True)
    return np.asarray(pos), Rotation.from_matrix(np.asarray(rot)).as_quat()


def retarget_joint(
    reference: Reference,
    state: ApproachState,
    robot: RobotModel,
    *,
    config: RetargetConfig = DEFAULT_RETARGET,
) -> RetargetResult:
    """Retarget ``reference`` to start at ``state`` with joint-absolute actions.

    Args:
        reference: The recorded interaction, with ``joints`` and actions (M, n + 1).
        state: The approach state, with ``joints`` (and optionally ``joint_velocity``).
        robot: The arm whose joints the actions command.
        config: Options; joint limits default to the 99th percentile of the reference's
            joint speeds (floored at 10 % and capped at the robot's limits).
    """
    if reference.joints is None or state.joints is None:
        raise ConfigError("joint-absolute retargeting needs reference.joints and state.joints")
    n = robot.nq
    if reference.joints.shape[1] != n or reference.actions.shape[1] != n + 1:
        raise ConfigError(f"reference joints (M, {n}) and actions (M, {n + 1}) expected")
    junction, pts = approach_geometry(reference, state, config)
    if pts is None:
        return RetargetResult.failed(
            RetargetStatus.NO_JUNCTION, junction.reason, junction, method=config.method
        )
    k = junction.index
    quats_wp = slerp(state.quat, reference.quats[k], np.linspace(0.0, 1.0, len(pts), dtype=float))
    ja = joint_approach(robot, pts, quats_wp, state.joints, reference.joints[k], config=config.ik)
    if not ja.converged or ja.max_step > config.max_joint_step:
        why = (f"IK along the approach: converged {int(ja.ik.converged.sum())}/"
               f"{len(ja.ik.converged)}, worst {ja.ik.position_error.max():.2e} m, "
               f"largest joint step {ja.max_step:.3f} rad")  # fmt: skip
        return RetargetResult.failed(RetargetStatus.IK_FAILED, why, junction, None, config.method)
    robot_lim = JointLimitsVA(robot.limits.velocity, robot.limits.acceleration)
    limits = config.joint_limits or joint_limits_from_demos(
        [reference.joints], reference.fps, robot=robot_lim, percentile=config.percentile
    )
    timed = time_joint_path(
        ja.joints,
        limits=limits,
        fps=reference.fps,
        start_speed=_start_speed(state.joint_velocity, ja.joints),
        end_speed=reference_speed(reference.joints, k, reference.fps),
        config=config.timing,
    )
    if not timed.ok:
        return RetargetResult.failed(
            RetargetStatus.TIMING_FAILED, timed.reason, junction, timed, config.method
        )
    pos, quats = _fk_all(robot, timed.positions)
    actions = joint_absolute_actions(timed.positions, state.gripper)
    return RetargetResult(
        status=RetargetStatus.OK,
        reason="",
        junction=junction,
        timing=timed,
        method=config.method,
        path=np.vstack([pts, reference.positions[k + 1 :]]),
        positions=np.vstack([pos, reference.positions[k + 1 :]]),
        quats=np.vstack([quats, reference.quats[k + 1 :]]),
        actions=np.vstack([actions, reference.actions[k:]]),
        approach_steps=len(timed.times) - 1,
        joints=np.vstack([timed.positions, reference.joints[k + 1 :]]),
    )
