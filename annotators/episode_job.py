"""One episode of ``rrs annotate`` as a job: columns in, per-frame labels and subtasks out.

The job needs nothing but its own rows and the shared settings (object ids fixed before
the run), so episodes can run in this process, in worker processes or as Ray tasks
(:mod:`dataset_tools.engine`) and give the same labels.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from numpy.typing import NDArray

from annotators.ee_pose import EEPoser, EESource
from annotators.gripper import GripperConfig
from annotators.labels import LabelParams, episode_labels
from annotators.motion import MotionConfig
from annotators.registry import TaskRegistry
from annotators.signals import GripperSource, episode_signals, sim_joint_source
from annotators.source import EpisodeColumns, EpisodeSpan
from annotators.subtasks import rules_from_events, segment_episode, segmentation_from_table
from annotators.target_naming import name_targets
from dataset_tools import schema
from dataset_tools.rain_meta import RainMeta, Subtask
from rrs.core.robots import RobotSpec


@dataclass(frozen=True)
class AnnotateShared:
    """What every episode job shares.

    Attributes:
        subtask_source: ``"events"`` or ``"meta"``.
        meta: SRC's ``meta/rain`` (or an empty one).
        registry: The task registry, if any.
        objects: Object name -> instance id, complete before the run.
        action_types: The action-type vocabulary.
        grip: Where the gripper and arm signals are.
        ee: Where EE poses come from; ``robot`` and ``state_names`` as for :class:`EEPoser`.
        robot: The robot, or None.
        state_names: Component names of ``observation.state``.
        gripper: Gripper-event thresholds.
        motion: Arm-hold thresholds.
        labels: Label sizes, alpha and completion window.
    """

    subtask_source: str
    meta: RainMeta
    registry: TaskRegistry | None
    objects: dict[str, int]
    action_types: list[str]
    grip: GripperSource
    ee: EESource
    robot: RobotSpec | None
    state_names: list[str] | None
    gripper: GripperConfig
    motion: MotionConfig
    labels: LabelParams


@dataclass(frozen=True)
class EpisodeJob:
    """One episode: its span, its columns, and the naming camera's masks (name -> (T, H, W))
    and RGB frames (T, H, W, 3) uint8, or None (targets are not named from the data)."""

    span: EpisodeSpan
    source: EpisodeColumns
    masks: dict[str, NDArray[Any]] | None = None
    frames: NDArray[Any] | None = None


@dataclass
class EpisodeAnnotation:
    """A job's result: labels (T, *shape) per feature, subtask rows, trailing frames."""

    episode: int
    labels: dict[str, NDArray[Any]]
    subtasks: list[Subtask]
    trailing: int


def annotate_episode(job: EpisodeJob, shared: AnnotateShared) -> EpisodeAnnotation:
    """Segment one episode, name its targets from masks, compute its per-frame labels."""
    span, src = job.span, job.source
    if shared.subtask_source == "meta":
        seg = segmentation_from_table(shared.meta.episode_subtasks(span.index), span.length)
    else:
        joints = sim_joint_source(src, shared.meta)
        sig = episode_signals(src, span, shared.grip, gripper=shared.gripper,
                              motion=shared.motion, joints=joints)  # fmt: skip
        rules = (
            shared.registry.resolve(span.task, episode=span.index)
            if shared.registry
            else rules_from_events(sig.events)
        )
        seg = segment_episode(sig, rules, objects=shared.objects)
    if job.masks is not None and job.frames is not None:
        seg = name_targets(seg, job.masks, job.frames, shared.objects)
    poser = EEPoser(shared.ee, shared.robot, shared.state_names)
    ee = poser(src.episode(span, schema.STATE))
    labels = episode_labels(ee, seg, src.episode(span, schema.ACTION),
                            action_types=shared.action_types, fps=src.fps,
                            params=shared.labels)  # fmt: skip
    return EpisodeAnnotation(span.index, labels, list(seg.subtasks), seg.trailing)
