"""One retarget label set at frame t from a synthesised trajectory (docs/method.md).

The reference is the subtask's recorded span ``start..end`` (EE poses and actions); the
approach starts at the EE pose at t with the gripper command of the hand state. From the
synthesised trajectory (approach samples p_0..p_T, then r_{k*+1}..r_{M-1}; actions: the
approach's, then the recorded a_{k*}..a_{M-1}, their gripper channel held closed while the
hand holds an object, :mod:`rrs.core.gripper_hold`):

- chunk: actions 0..H-1, the last one repeated with pad flag 1 past the trajectory's end;
- plan: the annotators' plan waypoints of frame 0 of the trajectory toward its
  interaction sample ``T + i_int - k*``;
- S_dist / S_align from the EE pose at t to the reference's interaction pose;
- action type and target of the reference (for release: the place target, paired with the
  held object); completion is 0 by definition and not stored.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from annotators.plan import plan_waypoints
from annotators.progress import s_align, s_dist
from dataset_tools.rain_meta import Subtask
from rrs.augment.features import METHOD_CODES
from rrs.augment.inputs import EpisodeData
from rrs.augment.run_settings import AugmentSettings
from rrs.core.actions import gripper_command
from rrs.core.candidate_types import HandState
from rrs.core.retarget_types import ApproachState, Reference, RetargetResult


@dataclass(frozen=True)
class LabelSet:
    """One accepted retarget label set (the values of one ``label.rrs.*`` slot).

    Attributes:
        action_type: Index into the action-type vocabulary.
        target_id: Instance id of the retarget target.
        reference_subtask: Episode-local index of the reference subtask.
        chunk: Action chunk (H, A).
        chunk_pad: 1 where the chunk runs past the trajectory (H,).
        plan: Plan waypoints (N, 3), m.
        distance: S_dist at t.
        alignment: S_align at t.
        junction_frame: Episode frame of the junction r_{k*} (reference start + k*).
        junction_score: S_{k*} (Eq. 7).
        method: ``label.rrs.approach_method`` code.
        approach_actions: The approach's actions (T, A), before the reused reference ones.
    """

    action_type: int
    target_id: int
    reference_subtask: int
    chunk: NDArray[np.float32]
    chunk_pad: NDArray[np.float32]
    plan: NDArray[np.float32]
    distance: float
    alignment: float
    junction_frame: int
    junction_score: float
    method: int
    approach_actions: NDArray[np.float32]


def reference_of(ep: EpisodeData, s: Subtask, fps: float) -> Reference:
    """The recorded interaction of subtask ``s``: its frames ``start..end``."""
    span = slice(s.start, s.end + 1)
    return Reference(
        positions=ep.ee[span, :3],
        quats=ep.ee[span, 3:],
        actions=ep.actions[span],
        fps=fps,
        interaction_index=s.interaction_frame - s.start,
        action_type=s.action_type,
    )


def approach_state(ep: EpisodeData, t: int, settings: AugmentSettings) -> ApproachState:
    """The EE at frame t: pose, backward-difference velocity, gripper held as it is."""
    velocity = (ep.ee[t, :3] - ep.ee[t - 1, :3]) * settings.fps if t > 0 else np.zeros(3)
    holding = int(ep.hand[t]) == HandState.HOLDING
    grip = gripper_command(holding, settings.space)
    return ApproachState(
        position=ep.ee[t, :3], quat=ep.ee[t, 3:], gripper=grip, velocity=velocity, holding=holding
    )


def chunk_of(actions: NDArray[np.float64], size: int) -> tuple[NDArray[np.float32], ...]:
    """Actions 0..size-1 (size, A) and pad flags (size,), repeating the last action."""
    idx = np.arange(size)
    pad = (idx >= len(actions)).astype(np.float32)
    return actions[np.minimum(idx, len(actions) - 1)].astype(np.float32), pad


def build_label_set(
    ep: EpisodeData, t: int, s: Subtask, result: RetargetResult, settings: AugmentSettings
) -> LabelSet:
    """The label set at frame ``t`` retargeting to subtask ``s`` (``result`` must be OK)."""
    k, steps = result.junction.index, result.approach_steps
    interaction = steps + (s.interaction_frame - s.start) - k
    chunk, pad = chunk_of(result.actions, settings.chunk)
    plan = plan_waypoints(result.positions, np.array([0]), interaction, points=settings.plan)[0]
    goal = ep.ee[s.interaction_frame]
    return LabelSet(
        action_type=settings.action_types.index(s.action_type),
        target_id=s.target_id,
        reference_subtask=s.index,
        chunk=chunk,
        chunk_pad=pad,
        plan=plan.astype(np.float32),
        distance=float(s_dist(ep.ee[t, :3], goal[:3], settings.alpha)),
        alignment=float(s_align(ep.ee[t, 3:], goal[3:])[0]),
        junction_frame=s.start + k,
        junction_score=float(result.junction.score),
        method=METHOD_CODES[result.method.value],
        approach_actions=result.actions[:steps].astype(np.float32),
    )
