"""One joint-absolute retarget label set: IK + joint TOPP-RA, the chunk in the dataset's units.

Junction and approach shape are Cartesian, on the FK poses ``label.ee_pose`` (Eq. 7-10);
:func:`rrs.core.retarget_joint.retarget_joint` solves IK along the approach seeded at the joints
at t and ending on the reference's recorded command a_{k*-1}, and times it in joint space
(the URDF's velocity limits, accelerations from the data). The approach targets go back to
the dataset's own action columns and units (degrees for an SO-101); after the junction the
recorded ``action`` rows are reused as they are (gripper reconciled while holding). The
stored label set must then pass :func:`validators.joint_trajectory.check_joint_label_set`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from dataset_tools.candidate_report import CHECK_REASONS
from dataset_tools.rain_meta import Subtask
from rrs.augment.inputs import EpisodeData
from rrs.augment.joint_space import JointSpace
from rrs.augment.label_set import LabelSet, build_label_set
from rrs.augment.run_settings import AugmentSettings
from rrs.core.actions import gripper_command
from rrs.core.candidate_types import HandState
from rrs.core.errors import ConfigError
from rrs.core.retarget_joint import command_reference, retarget_joint
from rrs.core.retarget_types import ApproachState, Reference
from validators.joint_trajectory import JointLabelSet, check_joint_label_set


def joint_reference(ep: EpisodeData, s: Subtask, js: JointSpace, fps: float) -> Reference:
    """Subtask ``s``'s frames start..end: FK poses, joints (rad), commands (rad + gripper)."""
    if ep.joints is None:
        raise ConfigError(f"episode {ep.episode}: joint-absolute augment needs its joints")
    span = slice(s.start, s.end + 1)
    return Reference(
        positions=ep.ee[span, :3],
        quats=ep.ee[span, 3:],
        actions=js.actions_to_rad(ep.actions[span]),
        fps=fps,
        interaction_index=s.interaction_frame - s.start,
        joints=ep.joints[span],
        action_type=s.action_type,
    )


def joint_references(ep: EpisodeData, js: JointSpace,
                     fps: float) -> dict[int, tuple[Reference, Reference]]:  # fmt: skip
    """Per subtask: its :func:`joint_reference` and that reference's command poses."""
    refs = {s.index: joint_reference(ep, s, js, fps) for s in ep.subtasks}
    robot = js.model()
    return {i: (ref, command_reference(robot, ref)) for i, ref in refs.items()}


def joint_state(ep: EpisodeData, t: int, settings: AugmentSettings) -> ApproachState:
    """Frame t: FK pose, joints (rad), backward-difference velocities, gripper held."""
    if ep.joints is None:
        raise ConfigError(f"episode {ep.episode}: joint-absolute augment needs its joints")
    fps = settings.fps
    vel = (ep.ee[t, :3] - ep.ee[t - 1, :3]) * fps if t > 0 else np.zeros(3)
    qd = (ep.joints[t] - ep.joints[t - 1]) * fps if t > 0 else np.zeros(ep.joints.shape[1])
    holding = int(ep.hand[t]) == HandState.HOLDING
    return ApproachState(
        position=ep.ee[t, :3],
        quat=ep.ee[t, 3:],
        gripper=gripper_command(holding, settings.space),
        velocity=vel,
        joints=ep.joints[t],
        joint_velocity=qd,
        holding=holding,
    )


def try_joint(
    ep: EpisodeData,
    t: int,
    s: Subtask,
    settings: AugmentSettings,
    refs: dict[int, tuple[Reference, Reference]],
) -> tuple[LabelSet | None, str, str]:
    """Synthesise one joint-absolute candidate: (label set, "", "") or (None, reason, msg).

    ``refs``: per subtask, its reference and the reference's command poses
    (:func:`joint_references`).
    """
    js = settings.joint
    if js is None or settings.joint_checks is None or ep.joints is None:
        raise ConfigError(f"episode {ep.episode}: joint-absolute augment needs joint settings")
    robot = js.model()
    ref, commands = refs[s.index]
    res = retarget_joint(ref, joint_state(ep, t, settings), robot, config=settings.retarget,
                         commands=commands)  # fmt: skip
    if not res.ok:
        return None, res.status.value, res.reason
    k, steps = res.junction.index, res.approach_steps
    recorded = ep.actions[s.start + k : s.end + 1].astype(np.float64, copy=True)
    recorded[:, js.action_gripper] = res.actions[steps:, -1]  # reconciled while holding
    actions = np.vstack([js.actions_from_rad(res.actions[:steps]), recorded])
    ls = build_label_set(ep, t, s, dataclasses.replace(res, actions=actions), settings)
    stored = js.actions_to_rad(ls.approach_actions.astype(np.float64))[:, :-1]
    cmd = js.actions_to_rad(ep.actions[s.start + max(k - 2, 0) : s.end + 1])[:, :-1]
    if k < 2 and ref.joints is not None:  # the pose before the junction: the measured start
        cmd = np.vstack([ref.joints[:1], cmd])
    check = JointLabelSet(
        label=f"frame {t}",
        start_joints=ep.joints[t],
        approach=stored,
        recorded=cmd,
        start_position=ep.ee[t, :3],
        method=res.method.value,
    )
    fk = lambda q: robot.fk_se3(q)[0]  # noqa: E731  (positions only: no quaternion)
    for name, (_, msg) in check_joint_label_set(check, settings.joint_checks, fk).items():
        if msg:
            return None, CHECK_REASONS[name], msg
    return ls, "", ""
