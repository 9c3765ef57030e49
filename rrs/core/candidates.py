"""Retarget candidate rules: which future subtasks may be retargeted to from frame t.

A pure function of the episode's subtask table, the frame, the hand state, the target
masks and the geometry (RAIN appendix, "Retarget augmentation"). Every subtask row gets a
decision; a rejection names the first rule it fails:

1. same episode; 2. after the current subtask (no past, no reverse); 3. the hand state
permits the action type (empty: grasp, close; holding: release, close); 4. not the
original completion edge (the subtask the demonstration itself performs next from t);
5. a release never reuses the current place target, and pairs the *held* object with
the future place target; 6. the target mask is non-empty; 7. it overlaps the current
object's mask at most ``max_overlap``; 8. its interaction point is >= ``min_distance``
from the EE.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.candidate_types import (
    CandidateDecision,
    CandidateRules,
    HandState,
    RejectReason,
    SubtaskLike,
)
from rrs.core.errors import ConfigError

__all__ = ["DEFAULT_RULES", "current_subtask", "evaluate_candidates"]

DEFAULT_RULES = CandidateRules()


def current_subtask(subtasks: Sequence[SubtaskLike], frame: int) -> SubtaskLike:
    """The subtask whose [start, end] holds ``frame`` (the first one if boundaries touch)."""
    for s in sorted(subtasks, key=lambda s: s.index):
        if s.start <= frame <= s.end:
            return s
    spans = [(s.index, s.start, s.end) for s in subtasks]
    raise ConfigError(f"frame {frame} lies in no subtask (index, start, end): {spans}")


def _place_target(rows: Sequence[SubtaskLike], cur: SubtaskLike, held: str) -> str | None:
    """Where the demonstration puts the held object: the current or next release's target."""
    for s in sorted(rows, key=lambda s: s.index):
        if s.index >= cur.index and s.action_type == "release" and s.held_object == held:
            return s.target
    return None


@dataclass(frozen=True)
class _Ctx:
    cur: SubtaskLike
    original_next: int
    place_target: str | None
    hand: HandState
    held: str
    ee: NDArray[np.float64]


def _decide(s: SubtaskLike, c: _Ctx, rules: CandidateRules, mask_pixels: Mapping[int, int],
            overlap: Mapping[int, float],
            points: Mapping[int, NDArray[np.float64]]) -> CandidateDecision:  # fmt: skip
    held = c.held if s.action_type == "release" else ""

    def rej(reason: RejectReason, msg: str) -> CandidateDecision:
        return CandidateDecision.reject(s, held, reason, msg)

    episode, current = getattr(s, "episode", None), getattr(c.cur, "episode", None)
    if episode is not None and episode != current:
        return rej(RejectReason.OTHER_EPISODE, f"episode {episode}, current {current}")
    if s.index <= c.cur.index:
        return rej(RejectReason.NOT_FUTURE, f"subtask {s.index} <= current {c.cur.index}")
    allowed = rules.allowed(c.hand)
    if s.action_type not in allowed:
        return rej(RejectReason.HAND_STATE, f"{s.action_type!r} with hand {c.hand.name.lower()}; "
                   f"allowed: {sorted(allowed)}")  # fmt: skip
    if s.index == c.original_next:
        return rej(RejectReason.ORIGINAL_EDGE, f"subtask {s.index} is what the demo does next")
    if s.action_type == "release" and c.place_target is not None and s.target == c.place_target:
        return rej(RejectReason.SAME_PLACE_TARGET, f"{c.held!r} already goes to {s.target!r}")
    pixels = mask_pixels.get(s.target_id)
    if pixels is None or pixels < rules.min_mask_pixels:
        return rej(RejectReason.EMPTY_MASK, f"target {s.target!r} (id {s.target_id}) mask has "
                   f"{pixels or 0} pixels < {rules.min_mask_pixels}")  # fmt: skip
    frac = float(overlap.get(s.target_id, 0.0))
    if frac > rules.max_overlap:
        return rej(RejectReason.MASK_OVERLAP, f"overlap {frac:.2f} > {rules.max_overlap}")
    point = points.get(s.index)
    if point is None:
        return rej(RejectReason.NO_INTERACTION_POINT, f"subtask {s.index} has no point")
    dist = float(np.linalg.norm(np.asarray(point, dtype=float) - c.ee))
    if dist < rules.min_distance:
        return rej(RejectReason.TOO_CLOSE, f"interaction point {dist:.3f} m from the EE "
                   f"< {rules.min_distance} m")  # fmt: skip
    return CandidateDecision.accept(s, held)


def evaluate_candidates(
    subtasks: Sequence[SubtaskLike],
    *,
    frame: int,
    hand: HandState,
    held_object: str,
    ee_position: NDArray[np.float64],
    interaction_points: Mapping[int, NDArray[np.float64]],
    mask_pixels: Mapping[int, int],
    mask_overlap: Mapping[int, float],
    rules: CandidateRules = DEFAULT_RULES,
) -> list[CandidateDecision]:
    """Decide, for every row of the subtask table, whether it is a retarget candidate at t.

    Args:
        subtasks: The episode's subtask table (rows with index, start, end,
            interaction_frame, action_type, target, target_id, held_object; an
            ``episode`` attribute, when present, restricts to the current episode).
        frame: The frame t (episode-local).
        hand: Hand state at t.
        held_object: Name of the held object ("" when empty).
        ee_position: EE position at t, shape (3,), m.
        interaction_points: Interaction point (3,) per subtask index, m.
        mask_pixels: Target-mask pixel count per target id at t (all views together).
        mask_overlap: Per target id, the fraction of the target mask's pixels inside the
            current object's mask at t (missing: 0).
        rules: Hand-state table and thresholds.

    Returns:
        One :class:`CandidateDecision` per row, in index order.
    """
    if not subtasks:
        return []
    ee = np.asarray(ee_position, dtype=float)
    if ee.shape != (3,):
        raise ConfigError(f"ee_position must have shape (3,), got {ee.shape}")
    cur = current_subtask(subtasks, frame)
    rows = [s for s in subtasks if getattr(s, "episode", None) == getattr(cur, "episode", None)]
    # what the demonstration does next from t: its own interaction, else the following one
    original_next = cur.index if frame <= cur.interaction_frame else cur.index + 1
    place = _place_target(rows, cur, held_object) if hand is HandState.HOLDING else None
    ctx = _Ctx(cur, original_next, place, hand, held_object, ee)
    ordered = sorted(subtasks, key=lambda s: (getattr(s, "episode", 0), s.index))
    return [_decide(s, ctx, rules, mask_pixels, mask_overlap, interaction_points) for s in ordered]
