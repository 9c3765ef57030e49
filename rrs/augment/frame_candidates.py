"""Retarget candidates at frame t, from the episode's labels (the rules of ``rrs.core.candidates``).

The rules need, at t: the hand state (``label.hand_state``), the held object, the EE
position (``label.ee_pose``), each subtask's interaction point (the EE position at its
interaction frame), target-mask pixel counts over all views and their overlap with the
*current object*: the held object when the hand holds one, else the current subtask's
target. The held object at t is the current subtask's ``held_object``, or its target once a
grasp subtask has closed on it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dataset_tools.mask_stats import ObjectOverlaps, overlap_fractions
from rrs.augment.inputs import EpisodeData
from rrs.augment.run_settings import AugmentSettings
from rrs.core.candidate_types import CandidateDecision, HandState, SubtaskLike
from rrs.core.candidates import current_subtask, evaluate_candidates


def held_object(current: SubtaskLike, hand: HandState) -> str:
    """Name of the object held at a frame of ``current`` ("" with an empty hand)."""
    if hand is not HandState.HOLDING:
        return ""
    if current.held_object:
        return current.held_object
    return current.target if current.action_type == "grasp" else ""


def interaction_points(ep: EpisodeData) -> dict[int, NDArray[np.float64]]:
    """Interaction point (3,) m per subtask index: the EE position at its interaction frame."""
    return {s.index: ep.ee[s.interaction_frame, :3].copy() for s in ep.subtasks}


def frame_decisions(
    ep: EpisodeData,
    t: int,
    counts: NDArray[np.int64],
    points: dict[int, NDArray[np.float64]],
    settings: AugmentSettings,
    *,
    overlaps: ObjectOverlaps | None = None,
) -> tuple[list[CandidateDecision], str]:
    """The rule decision on every subtask row at frame ``t``, and the held object.

    Args:
        ep: The episode.
        t: Episode-local frame.
        counts: Pixel count per instance id at t over all views (256,).
        points: :func:`interaction_points` of the episode.
        settings: Rules and object ids.
        overlaps: Per-object mask overlaps of the episode (``label.object_masks``); without
            them the overlap comes from the id maps, where it is 0 for any other object.
    """
    hand = HandState(int(ep.hand[t]))
    cur = current_subtask(ep.subtasks, t)
    held = held_object(cur, hand)
    current_id = settings.object_id(held) if held else cur.target_id
    pixels = {s.target_id: int(counts[s.target_id]) for s in ep.subtasks if s.target_id > 0}
    decisions = evaluate_candidates(
        ep.subtasks,
        frame=t,
        hand=hand,
        held_object=held,
        ee_position=ep.ee[t, :3],
        interaction_points=points,
        mask_pixels=pixels,
        mask_overlap=(
            overlaps.fractions(t, current_id)
            if overlaps is not None
            else overlap_fractions(counts, current_id)
        ),
        rules=settings.rules,
    )
    return decisions, held
