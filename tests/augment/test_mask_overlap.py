"""The mask-overlap rule from each object's own mask, on a constructed occlusion."""

from __future__ import annotations

import numpy as np

from annotators.masks import compose_ids, object_bits
from dataset_tools.mask_stats import object_overlaps, overlap_fractions, pixel_counts
from dataset_tools.rain_meta import Subtask
from rrs.core.candidate_types import HandState, RejectReason
from rrs.core.candidates import evaluate_candidates

CUBE, BLOCK, OTHER, PLATE = 1, 2, 4, 5


def _scene() -> dict[int, np.ndarray]:
    """Frame 0: the held cube (rows 2..9) in front of most of the plate (rows 4..9);
    frame 1: the cube lifted clear of it. A second plate never overlaps. (2, 12, 12)."""
    cube = np.zeros((2, 12, 12), bool)
    cube[0, 2:10, 2:10] = True
    cube[1, 0:3, 2:10] = True
    plate = np.zeros((2, 12, 12), bool)
    plate[:, 4:10, 3:9] = True  # 36 px, 30 of them behind the cube in frame 0
    plate[:, 10:12, 3:6] = True  # 6 px that stay visible
    other = np.zeros((2, 12, 12), bool)
    other[:, 0:2, 10:12] = True
    return {CUBE: cube, PLATE: plate, OTHER: other}


def test_overlap_fractions_from_each_objects_mask() -> None:
    masks = _scene()
    ov = object_overlaps([object_bits(masks)], [CUBE, PLATE, OTHER])
    np.testing.assert_array_equal(ov.areas[PLATE], [42, 42])
    np.testing.assert_array_equal(ov.inter[(PLATE, CUBE)], [36, 0])
    frac = ov.fractions(0, CUBE)
    assert frac[PLATE] == 36 / 42 and frac[OTHER] == 0.0 and frac[CUBE] == 1.0
    assert ov.fractions(1, CUBE)[PLATE] == 0.0
    # two views add up
    two = object_overlaps([object_bits(masks)] * 2, [CUBE, PLATE])
    assert two.fractions(0, CUBE)[PLATE] == 36 / 42
    # the id map of the same scene cannot see it: one id per pixel
    counts = pixel_counts([compose_ids(masks)])
    assert overlap_fractions(counts[0], CUBE).get(PLATE, 0.0) == 0.0


def test_release_onto_a_hidden_plate_is_rejected_then_accepted() -> None:
    rows = [
        Subtask(0, 0, 0, 9, 5, "grasp", "cube", CUBE),
        Subtask(0, 1, 10, 30, 25, "release", "other", OTHER, held_object="cube"),
        Subtask(0, 2, 31, 50, 45, "grasp", "block", BLOCK),
        Subtask(0, 3, 51, 70, 65, "release", "plate", PLATE, held_object="block"),
    ]
    masks = _scene()
    ov = object_overlaps([object_bits(masks)], [CUBE, PLATE, OTHER])
    points = {i: np.array([0.5, 0.1 * i, 0.1]) for i in range(4)}

    def decide(t: int) -> dict[int, object]:
        got = evaluate_candidates(
            rows, frame=7, hand=HandState.HOLDING, held_object="cube",
            ee_position=np.array([0.0, 0.0, 0.5]), interaction_points=points,
            mask_pixels={PLATE: int(ov.areas[PLATE][t]), OTHER: 4, BLOCK: 9, CUBE: 64},
            mask_overlap=ov.fractions(t, CUBE),
        )  # fmt: skip
        return {d.subtask_index: d.reason for d in got}

    # holding the cube, "release onto the plate" pairs the cube with the plate (subtask 3)
    assert decide(0)[3] is RejectReason.MASK_OVERLAP  # the plate is 86 % behind the cube
    assert decide(1)[3] is None  # lifted clear: the same release is a candidate
