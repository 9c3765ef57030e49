"""Retarget a reference interaction with joint-absolute actions.

The Cartesian approach of :mod:`rrs.core.retarget` (junction, Hermite or line, slerped
orientation at the waypoints, on FK poses) is turned into joint waypoints by IK
(:func:`rrs.core.joint_approach.joint_approach`) seeded at the current joints and ending on the
reference's recorded *command* at the junction, ``a_{k*-1}`` (the joint target that took
the reference to r_{k*}), so the next action of the chunk, the recorded ``a_{k*}``,
continues the recorded command stream without a jump even where the commands lead the
measured joints (a leader arm); over the last ``config.joint_blend`` metres the joints
follow the recorded commands' joint tangent there, so it continues without a kink either.
Timed by TOPP-RA under joint limits (end speed and direction: the chunk's next step,
a_{k*} - a_{k*-1}) and sampled at the reference's fps. Actions are ``(q_{k+1}, gripper)``
along the approach, then the reference's recorded actions from k* on, unchanged but for
the gripper channel while holding (:mod:`rrs.core.gripper_hold`). EE poses are FK of the
timed joints. Junction and approach are chosen on the poses the recorded commands reach
(:func:`command_reference`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core.actions import joint_absolute_actions
from rrs.core.errors import ConfigError
from rrs.core.joint_approach import joint_approach
from rrs.core.junction import JunctionResult, ranked_junctions
from rrs.core.limits import joint_limits_from_demos
from rrs.core.orientation import slerp
from rrs.core.retarget import (
    approach_geometry,
    approach_waypoints,
    first_retarget,
    reused_actions,
)
from rrs.core.retarget_types import (
    DEFAULT_RETARGET,
    ApproachState,
    Reference,
    RetargetConfig,
    RetargetResult,
    RetargetStatus,
)
from rrs.core.robot import RobotModel
from rrs.core.timing import JointLimitsVA, time_joint_path


def _start_speed(qd: NDArray[np.float64] | None, joints: NDArray[np.float64]) -> float:
    direction = joints[1] - joints[0]
    norm = float(np.linalg.norm(direction))
    if qd is None or norm < 1e-12:
        return 0.0
    return max(0.0, float(np.asarray(qd, dtype=float) @ direction) / norm)


def _joint_tangent(reference: Reference, k: int) -> NDArray[np.float64] | None:
    """dq/ds of the recorded commands' next step at k (n,), rad per metre of EE path; None
    at rest.

    The step the chunk takes after the approach, ``a_{k*} - a_{k*-1}``: a central difference
    would also weigh the step into k, which at k = 1 is the jump from the measured start to
    the first command (a leader arm's lead).
    """
    q = np.asarray(reference.joints, dtype=float)
    if not 0 < k < len(q) - 1:
        return None
    ds = float(np.linalg.norm(reference.positions[k + 1] - reference.positions[k]))
    return (q[k + 1] - q[k]) / ds if ds > 1e-9 else None


def _fk_all(robot: RobotModel, joints: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    pos, rot = zip(*(robot.fk_se3(q) for q in joints), strict=True)
    return np.asarray(pos), Rotation.from_matrix(np.asarray(rot)).as_quat()


def command_reference(robot: RobotModel, reference: Reference) -> Reference:
    """The reference as its commands place the EE: c_0 = FK(q_0), c_k = FK(a_{k-1}).

    Junction, tangent and approach are chosen on these poses, so the approach ends where
    the recorded command a_{k*-1} puts the EE and the recorded commands after it continue
    the path. For an arm that tracks its commands (a_{k-1} = q_k) they are the measured
    poses; for a leader arm they run a few frames ahead of them.
    """
    if reference.joints is None:
        raise ConfigError("joint-absolute retargeting needs reference.joints")
    q_cmd = np.vstack([reference.joints[:1], reference.actions[:-1, : robot.nq]])
    pos, quats = _fk_all(robot, q_cmd)
    flip = np.sum(quats * reference.quats, axis=1) < 0  # keep the recorded hemisphere
    quats[flip] *= -1.0
    return dataclasses.replace(reference, positions=pos, quats=quats, joints=q_cmd)


def retarget_joint(
    reference: Reference,
    state: ApproachState,
    robot: RobotModel,
    *,
    config: RetargetConfig = DEFAULT_RETARGET,
    commands: Reference | None = None,
) -> RetargetResult:
    """Retarget ``reference`` to start at ``state`` with joint-absolute actions.

    Args:
        reference: The recorded interaction, with ``joints`` and actions (M, n + 1).
        state: The approach state, with ``joints`` (and optionally ``joint_velocity``).
        robot: The arm whose joints the actions command.
        config: Options; joint limits default to the 99th percentile of the reference's
            joint speeds (floored at 10 % and capped at the robot's limits).
        commands: ``command_reference(robot, reference)``, for a caller that retargets many
            states onto one reference (the FK of every command); computed here if None.

    Returns:
        The result; ``joints`` holds the approach's joint samples then the reference's
        recorded joints after k*; a failure is a status with a reason (``ik_failed``: the
        arm cannot follow the approach).
    """
    if reference.joints is None or state.joints is None:
        raise ConfigError("joint-absolute retargeting needs reference.joints and state.joints")
    n = robot.nq
    if reference.joints.shape[1] != n or reference.actions.shape[1] != n + 1:
        raise ConfigError(f"reference joints (M, {n}) and actions (M, {n + 1}) expected")
    measured = reference
    reference = commands if commands is not None else command_reference(robot, measured)
    q_cmd = np.asarray(reference.joints, dtype=np.float64)
    junction, pts = approach_geometry(reference, state, config)
    if pts is None:
        return RetargetResult.failed(
            RetargetStatus.NO_JUNCTION, junction.reason, junction, method=config.method
        )
    robot_lim = JointLimitsVA(robot.limits.velocity, robot.limits.acceleration)
    limits = config.joint_limits or joint_limits_from_demos(
        [q_cmd], reference.fps, robot=robot_lim, percentile=config.percentile
    )
    tries = ranked_junctions(junction, reference.positions, config.joint_junction_tries,
                             spacing=config.joint_junction_spacing)  # fmt: skip
    return first_retarget(
        tries,
        lambda cand: _retarget_at(measured, reference, state, robot, cand, limits, config),
        retry=lambda res: not res.ok,
    )


def _retarget_at(
    measured: Reference,
    reference: Reference,
    state: ApproachState,
    robot: RobotModel,
    junction: JunctionResult,
    limits: JointLimitsVA,
    config: RetargetConfig,
) -> RetargetResult:
    """The joint retarget through one junction (IK or timing may fail)."""
    q_cmd = np.asarray(reference.joints, dtype=np.float64)
    pts = approach_waypoints(state, junction, config)
    k = junction.index
    quats_wp = slerp(state.quat, reference.quats[k], np.linspace(0.0, 1.0, len(pts), dtype=float))
    q_end = q_cmd[k]  # = a_{k*-1}, the recorded command that reached the junction
    ja = joint_approach(robot, pts, quats_wp, np.asarray(state.joints), q_end, config=config.ik,
                        end_tangent=_joint_tangent(reference, k),
                        blend_length=config.joint_blend,
                        blend_tolerance=config.joint_blend_tolerance)  # fmt: skip
    if not ja.converged or ja.max_step > config.max_joint_step:
        why = (f"the arm cannot follow the approach: IK converged "
               f"{int(ja.ik.converged.sum())}/{len(ja.ik.converged)}, worst "
               f"{ja.ik.position_error.max():.2e} m / {ja.ik.rotation_error.max():.2e} rad, "
               f"largest joint step {ja.max_step:.3f} rad")  # fmt: skip
        return RetargetResult.failed(RetargetStatus.IK_FAILED, why, junction, None, config.method)
    # end at the speed and in the direction of the chunk's next step a_{k*} - a_{k*-1} (no
    # jump in speed, no kink in joint space); when that end cannot be timed, the free
    # spline end, whose join the checks then judge
    v0 = _start_speed(state.joint_velocity, ja.joints)
    v1 = float(np.linalg.norm(q_cmd[k + 1] - q_cmd[k])) * reference.fps
    for end in (q_cmd[k + 1] - q_cmd[k], None):
        timed = time_joint_path(ja.joints, limits=limits, fps=reference.fps, start_speed=v0,
                                end_speed=v1, config=config.timing, end_tangent=end)  # fmt: skip
        if timed.ok:
            break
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
        positions=np.vstack([pos, measured.positions[k + 1 :]]),
        quats=np.vstack([quats, measured.quats[k + 1 :]]),
        actions=reused_actions(actions, reference, state, k),
        approach_steps=len(timed.times) - 1,
        joints=np.vstack([timed.positions, np.asarray(measured.joints)[k + 1 :]]),
    )
