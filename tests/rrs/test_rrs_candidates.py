"""Retarget candidate rules, including the paper's microwave example."""

from __future__ import annotations

import numpy as np
import pytest

from dataset_tools.rain_meta import Subtask
from rrs.core.candidate_types import CandidateRules, HandState, RejectReason
from rrs.core.candidates import evaluate_candidates

MUG, MICROWAVE, DOOR, BOWL, PLATE_L, PLATE_R = 1, 2, 3, 4, 5, 6


def _kitchen() -> list[Subtask]:
    return [
        Subtask(0, 0, 0, 30, 25, "grasp", "mug", MUG),
        Subtask(0, 1, 31, 60, 55, "release", "microwave", MICROWAVE, "mug"),
        Subtask(0, 2, 61, 90, 85, "close", "microwave_door", DOOR),
    ]


POINTS = {0: np.array([0.5, 0.0, 0.1]), 1: np.array([0.6, 0.3, 0.2]),
          2: np.array([0.6, 0.4, 0.3]), 3: np.array([0.4, -0.2, 0.1]),
          4: np.array([0.3, 0.3, 0.1]), 5: np.array([0.3, -0.3, 0.1])}  # fmt: skip
PIXELS = {MUG: 400, MICROWAVE: 5000, DOOR: 3000, BOWL: 500, PLATE_L: 900, PLATE_R: 900}
EE = np.array([0.45, 0.05, 0.3])


def _run(rows, frame, hand, held="", **kw):
    args = dict(ee_position=EE, interaction_points=POINTS, mask_pixels=PIXELS, mask_overlap={})
    args.update(kw)
    return {d.subtask_index: d for d in evaluate_candidates(
        rows, frame=frame, hand=hand, held_object=held, **args)}  # fmt: skip


@pytest.mark.parametrize("frame", [28, 40])
def test_microwave_example(frame: int) -> None:
    # holding the mug (after the grasp at 25, or inside the place subtask)
    d = _run(_kitchen(), frame, HandState.HOLDING, "mug")
    assert not d[1].accepted  # place the mug in the microwave: the original progression
    expected = RejectReason.ORIGINAL_EDGE if frame == 28 else RejectReason.NOT_FUTURE
    assert d[1].reason is expected
    assert d[2].accepted and d[2].reason is None  # close the microwave door: a candidate
    assert d[0].reason is RejectReason.NOT_FUTURE  # never past subtasks


def test_hand_state_table_and_configurable() -> None:
    d = _run(_kitchen(), 10, HandState.EMPTY)
    assert d[1].reason is RejectReason.HAND_STATE  # release with an empty hand
    assert d[2].accepted  # close with an empty hand
    no_close = CandidateRules(empty_actions=frozenset({"grasp"}))
    d = _run(_kitchen(), 10, HandState.EMPTY, rules=no_close)
    assert d[2].reason is RejectReason.HAND_STATE and "allowed" in d[2].message


def _two_objects() -> list[Subtask]:
    return [
        Subtask(0, 0, 0, 20, 15, "grasp", "mug", MUG),
        Subtask(0, 1, 21, 40, 35, "release", "plate_left", PLATE_L, "mug"),
        Subtask(0, 2, 41, 60, 55, "grasp", "bowl", BOWL),
        Subtask(0, 3, 61, 80, 75, "release", "plate_left", PLATE_L, "bowl"),
        Subtask(0, 4, 81, 100, 95, "grasp", "mug", MUG),
        Subtask(0, 5, 101, 120, 115, "release", "plate_right", PLATE_R, "mug"),
    ]


def test_release_pairs_held_object_and_never_reuses_the_place_target() -> None:
    d = _run(_two_objects(), 18, HandState.HOLDING, "mug")
    assert d[1].reason is RejectReason.ORIGINAL_EDGE
    assert d[2].reason is RejectReason.HAND_STATE  # grasp while holding
    assert d[3].reason is RejectReason.SAME_PLACE_TARGET  # the mug's own place target
    assert d[5].accepted
    assert d[5].held_object == "mug" and d[5].target == "plate_right"
    # holding the bowl: a future release of the mug becomes "bowl on plate_right"
    d = _run(_two_objects(), 58, HandState.HOLDING, "bowl")
    assert d[5].accepted and d[5].held_object == "bowl"
    assert d[3].reason is RejectReason.ORIGINAL_EDGE


def test_masks_distance_and_episodes() -> None:
    rows = _kitchen()
    d = _run(rows, 40, HandState.HOLDING, "mug", mask_pixels={DOOR: 0})
    assert d[2].reason is RejectReason.EMPTY_MASK
    d = _run(rows, 40, HandState.HOLDING, "mug", mask_overlap={DOOR: 0.8})
    assert d[2].reason is RejectReason.MASK_OVERLAP and "0.80" in d[2].message
    assert _run(rows, 40, HandState.HOLDING, "mug", mask_overlap={DOOR: 0.5})[2].accepted
    near = {**POINTS, 2: EE + np.array([0.0, 0.02, 0.0])}
    d = _run(rows, 40, HandState.HOLDING, "mug", interaction_points=near)
    assert d[2].reason is RejectReason.TOO_CLOSE
    far = {**POINTS, 2: EE + np.array([0.0, 0.031, 0.0])}
    assert _run(rows, 40, HandState.HOLDING, "mug", interaction_points=far)[2].accepted
    other = [*rows, Subtask(1, 3, 0, 30, 25, "close", "microwave_door", DOOR)]
    decisions = evaluate_candidates(other, frame=40, hand=HandState.HOLDING, held_object="mug",
                                    ee_position=EE, interaction_points=POINTS,
                                    mask_pixels=PIXELS, mask_overlap={})  # fmt: skip
    foreign = [c for c in decisions if c.subtask_index == 3]
    assert foreign[0].reason is RejectReason.OTHER_EPISODE
    for c in decisions:
        assert c.accepted == (c.reason is None) and (c.accepted or c.message)
