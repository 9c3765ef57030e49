"""The per-episode signals segmentation reads: gripper events, arm holds, scene joints."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from annotators.gripper import GripperConfig, gripper_events, width_columns
from annotators.motion import MotionConfig, still_frames
from annotators.sim_joint import SimJointReader
from annotators.source import EpisodeSpan, SourceDataset
from annotators.subtasks import EpisodeSignals
from dataset_tools import schema
from dataset_tools.rain_meta import ActionSpace, RainMeta

JointSource = Callable[[], SimJointReader]


def sim_joint_source(src: SourceDataset, meta: RainMeta) -> JointSource | None:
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


def episode_signals(src: SourceDataset, span: EpisodeSpan, space: ActionSpace, *,
                    gripper: GripperConfig, motion: MotionConfig,
                    joints: JointSource | None) -> EpisodeSignals:  # fmt: skip
    """Gripper events (width = sum of |gripper/finger state components|), holds, joints.

    Args:
        src: The dataset.
        span: The episode.
        space: The action convention (gripper values; EE-delta or joint-absolute arm part).
        gripper: Gripper-event thresholds.
        motion: Arm-hold thresholds.
        joints: Scene-joint reader source for ``sim_joint`` rules, or ``None``.
    """
    state, actions = src.episode(span, schema.STATE), src.episode(span, schema.ACTION)
    wcols = width_columns(src.state_names)
    width = np.abs(state[:, wcols]).sum(axis=1) if wcols else None
    events = gripper_events(actions, width, space=space, config=gripper)
    arm = 6 if space.kind == "ee_delta" else src.action_dim - 1
    still = still_frames(actions, kind=space.kind, arm_dims=arm, config=motion)
    joint = None
    if joints is not None:
        sim = src.episode(span, schema.SIM_STATE)
        reader = joints

        def joint(name: str) -> Any:
            return reader().joint(sim, name)

    return EpisodeSignals(span.index, span.length, tuple(events), still,
                          hold_search=int(round(motion.hold_search_s * src.fps)),
                          min_hold=motion.min_hold_frames, joint=joint)  # fmt: skip
