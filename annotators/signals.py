"""The per-episode signals segmentation reads: gripper events, arm holds, scene joints."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from annotators.gripper import GripperConfig, command_events, follower_events
from annotators.gripper_range import GripperRange
from annotators.motion import MotionConfig, still_frames
from annotators.sim_joint import SimJointReader
from annotators.source import EpisodeColumns, EpisodeSpan, SourceDataset
from annotators.subtasks import EpisodeSignals
from dataset_tools import schema
from dataset_tools.rain_meta import ActionSpace, RainMeta
from rrs.core.joint_names import JointColumns, match_joints
from rrs.core.robots import RobotSpec

JointSource = Callable[[], SimJointReader]


def sim_joint_source(src: SourceDataset | EpisodeColumns, meta: RainMeta) -> JointSource | None:
    """A lazily built :class:`SimJointReader` when SRC carries simulator states, else ``None``.

    The scene is loaded only if a registry rule asks for a joint.
    """
    if schema.SIM_STATE not in src.features or "sim_state_spec" not in meta.extra:
        return None
    cache: list[SimJointReader] = []

    def get() -> SimJointReader:
        if not cache:
            cache.append(SimJointReader(src.root, str(meta.extra["sim_state_spec"])))
        return cache[0]

    return get


@dataclass(frozen=True)
class GripperSource:
    """Where one dataset's gripper and arm signals are.

    Attributes:
        robot: The robot (units, gripper range), or ``None`` (no kinematics given).
        state: The robot's components in ``observation.state`` (the follower), or ``None``.
        action: The robot's components in ``action`` (joint-absolute), or ``None``.
        space: The action space.
        range: The open..closed range the follower's events are read against (``None``:
            the robot's, :meth:`RobotSpec.gripper_fraction`).
    """

    robot: RobotSpec | None
    state: JointColumns | None
    action: JointColumns | None
    space: ActionSpace
    range: GripperRange | None = None

    def note(self) -> str:
        """What to change when an expected gripper event is not found."""
        if self.robot is None or self.state is None or self.state.gripper is None:
            return ("the events come from the commanded gripper (the state has no gripper "
                    "component): pass --robot so that the follower's is read")  # fmt: skip
        r = self.range or GripperRange(self.robot.gripper_open, self.robot.gripper_closed,
                                       "robot")  # fmt: skip
        return (f"{r.describe()}; pass --gripper-open/--gripper-closed (the dataset's units) "
                "to read them against another range")  # fmt: skip


def gripper_source(src: SourceDataset, robot: RobotSpec | None, space: ActionSpace
                   ) -> GripperSource:  # fmt: skip
    """Match the robot's joints in ``observation.state`` and (joint-absolute) ``action``."""
    state = action = None
    if robot is not None:
        state = match_joints(robot, src.state_names, feature=schema.STATE)
        if space.kind == "joint_absolute":
            action = match_joints(robot, src.action_names, feature=schema.ACTION)
    return GripperSource(robot, state, action, space)


def episode_signals(src: EpisodeColumns, span: EpisodeSpan, grip: GripperSource, *,
                    gripper: GripperConfig, motion: MotionConfig,
                    joints: JointSource | None) -> EpisodeSignals:  # fmt: skip
    """Gripper events (from the follower's gripper state), arm holds, scene joints.

    Events come from the follower's gripper component of ``observation.state`` relative to
    the robot's open/closed range (:func:`annotators.gripper.follower_events`); without one,
    from the commanded gripper (:func:`annotators.gripper.command_events`). Holds come from
    the commanded arm motion: EE-delta action norms, or joint-target steps in radians.

    Args:
        src: The episode's columns.
        span: The episode.
        grip: The robot's components and the action space.
        gripper: Gripper-event thresholds (fractions of the open..closed range).
        motion: Arm-hold thresholds.
        joints: Scene-joint reader source for ``sim_joint`` rules, or ``None``.
    """
    state, actions = src.episode(span, schema.STATE), src.episode(span, schema.ACTION)
    space, robot = grip.space, grip.robot
    if grip.action is not None and robot is not None:
        arm = robot.arm_to_rad(grip.action.arm_values(actions))
        still = still_frames(arm, kind="joint_absolute", arm_dims=robot.n_arm, config=motion)
    else:
        dims = 6 if space.kind == "ee_delta" else src.action_dim - 1
        still = still_frames(actions, kind=space.kind, arm_dims=dims, config=motion)
    follower = grip.state.gripper_values(state) if grip.state is not None else None
    if follower is not None and robot is not None:
        closure = (grip.range.closure(follower) if grip.range is not None
                   else robot.gripper_fraction(follower))  # fmt: skip
        events = follower_events(closure, config=gripper, still=still)
    else:
        events = command_events(actions, open_value=space.gripper_open,
                                closed_value=space.gripper_closed)  # fmt: skip
    joint = None
    if joints is not None:
        sim = src.episode(span, schema.SIM_STATE)
        reader = joints

        def joint(name: str) -> Any:
            return reader().joint(sim, name)

    return EpisodeSignals(span.index, span.length, tuple(events), still,
                          hold_search=int(round(motion.hold_search_s * src.fps)),
                          min_hold=motion.min_hold_frames, joint=joint,
                          gripper_note=grip.note())  # fmt: skip
