"""Types of the retarget candidate rules: hand state, rules table, decisions, reasons."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol


class SubtaskLike(Protocol):
    """One row of a subtask table; ``dataset_tools.rain_meta.Subtask`` satisfies it."""

    @property
    def index(self) -> int: ...
    @property
    def start(self) -> int: ...
    @property
    def end(self) -> int: ...
    @property
    def interaction_frame(self) -> int: ...
    @property
    def action_type(self) -> str: ...
    @property
    def target(self) -> str: ...
    @property
    def target_id(self) -> int: ...
    @property
    def held_object(self) -> str: ...


class HandState(enum.IntEnum):
    """Hand state, as stored in ``label.hand_state``."""

    EMPTY = 0
    HOLDING = 1


class RejectReason(enum.Enum):
    """Why a subtask is not a retarget candidate at frame t (first failing rule)."""

    OTHER_EPISODE = "other_episode"
    NOT_FUTURE = "not_future"
    HAND_STATE = "hand_state"
    ORIGINAL_EDGE = "original_edge"
    SAME_PLACE_TARGET = "same_place_target"
    EMPTY_MASK = "empty_mask"
    MASK_OVERLAP = "mask_overlap"
    NO_INTERACTION_POINT = "no_interaction_point"
    TOO_CLOSE = "too_close"


@dataclass(frozen=True)
class CandidateRules:
    """The configurable rules.

    Attributes:
        empty_actions: Action types an empty hand may retarget to.
        holding_actions: Action types a holding hand may retarget to.
        max_overlap: Largest fraction of the target mask inside the current object's mask.
        min_mask_pixels: Smallest target-mask pixel count that counts as valid.
        min_distance: Smallest distance from the EE to the interaction point, m.
    """

    empty_actions: frozenset[str] = frozenset({"grasp", "close"})
    holding_actions: frozenset[str] = frozenset({"release", "close"})
    max_overlap: float = 0.5
    min_mask_pixels: int = 1
    min_distance: float = 0.03

    def allowed(self, hand: HandState) -> frozenset[str]:
        """Action types permitted with ``hand``."""
        return self.holding_actions if hand is HandState.HOLDING else self.empty_actions


@dataclass(frozen=True)
class CandidateDecision:
    """The decision on one subtask row.

    Attributes:
        subtask_index: The row's episode-local index.
        action_type: Its action type.
        target: Its target name (for release: the place target).
        target_id: Its target instance id.
        held_object: For release, the object *currently held* (paired with the place
            target), never the row's own source object; "" otherwise.
        accepted: Whether it is a candidate.
        reason: The first rule it fails (None when accepted).
        message: Explanation with figures ("" when accepted).
    """

    subtask_index: int
    action_type: str
    target: str
    target_id: int
    held_object: str
    accepted: bool
    reason: RejectReason | None
    message: str

    @classmethod
    def accept(cls, s: SubtaskLike, held: str) -> CandidateDecision:
        """An accepted decision for row ``s``."""
        return cls(s.index, s.action_type, s.target, s.target_id, held, True, None, "")

    @classmethod
    def reject(cls, s: SubtaskLike, held: str, reason: RejectReason, msg: str) -> CandidateDecision:
        """A rejected decision for row ``s``."""
        return cls(s.index, s.action_type, s.target, s.target_id, held, False, reason, msg)
