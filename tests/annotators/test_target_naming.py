"""Grasp and release targets named from tracked masks, on constructed clips."""

from __future__ import annotations

import numpy as np

from annotators.subtasks import Segmentation
from annotators.target_naming import grasped_object, name_targets, placed_on, region_under
from dataset_tools.rain_meta import Subtask

T, H, W = 40, 32, 48


def _clip() -> dict[str, np.ndarray]:
    """A cube carried from x=5 to x=30 over frames 10..30 and set down on the right plate;
    the left plate's visible part changes as the arm passes over it (frames 15..20)."""
    cube = np.zeros((T, H, W), bool)
    left = np.zeros((T, H, W), bool)
    right = np.zeros((T, H, W), bool)
    for t in range(T):
        x = 5 + int(round(25 * np.clip((t - 10) / 20, 0, 1)))
        cube[t, 18:21, x : x + 3] = True
        left[t, 20:26, 2:14] = True
        right[t, 20:26, 26:38] = True
        if 15 <= t <= 20:
            left[t, 20:26, 2:9] = False  # occluded: its centroid shifts by 3 px
    return {"cube": cube, "left_plate": left, "right_plate": right}


COLOURS = {"left_plate": (230, 220, 60), "right_plate": (240, 240, 240), "cube": (200, 30, 30)}


def _frames(masks: dict[str, np.ndarray]) -> np.ndarray:
    """The clip rendered (T, H, W, 3): tan table, plates, the cube on top; a grey arm over
    the left plate in frames 15..20 and over the right one in frames 33..34."""
    img = np.empty((T, H, W, 3), np.uint8)
    img[:] = (170, 140, 100)
    for name in ("left_plate", "right_plate", "cube"):
        img[masks[name]] = COLOURS[name]
    img[15:21, 20:26, 2:9] = (90, 90, 90)
    img[33:35, 20:26, 26:38] = (90, 90, 90)
    return img


def test_the_grasped_object_is_the_one_that_leaves_with_the_gripper() -> None:
    masks = _clip()
    frames = _frames(masks)
    lost = {**masks, "cube": masks["cube"].copy()}
    lost["cube"][12:] = False  # the tracker lost the cube in the fingers: its place tells
    for m in (masks, lost):
        assert grasped_object(m, frames, 10, 30) == "cube"
    # the left plate is hidden by the arm for the first half of the hold only
    pair = {k: masks[k] for k in ("left_plate", "right_plate")}
    assert grasped_object(pair, frames, 10, 30) in pair  # neither left: no crash
    still = {k: np.repeat(v[:1], T, axis=0) for k, v in masks.items()}
    still["cube"] = masks["cube"]
    assert grasped_object(still, frames, 0, 9) in still  # nothing moved yet: some object


def test_a_release_whose_held_object_was_lost_is_named_from_the_image() -> None:
    masks = _clip()
    frames = _frames(masks)
    lost = {**masks, "cube": masks["cube"].copy()}
    lost["cube"][12:] = False
    assert region_under(lost, "cube", 30) == "left_plate"  # no held mask: a blind guess
    # the cube lies on the right plate from frame 30; the arm over it at 33..34 passes
    assert placed_on(lost, frames, "cube", since=10, frame=30, until=39) == "right_plate"
    assert placed_on(masks, frames, "cube", since=10, frame=30, until=39) == "right_plate"


def test_the_release_target_is_the_region_under_the_held_object() -> None:
    masks = _clip()
    assert region_under(masks, "cube", 30) == "right_plate"
    assert region_under(masks, "cube", 0) == "left_plate"  # at the start it sits on the left
    far = {k: v.copy() for k, v in masks.items()}
    far["cube"][:] = False
    far["cube"][:, 2:4, 20:22] = True  # above both, touching neither: the nearest wins
    assert region_under(far, "cube", 5) in ("left_plate", "right_plate")


def test_name_targets_fills_only_unnamed_rows_and_the_held_object() -> None:
    rows = (
        Subtask(0, 0, 0, 12, 10, "grasp", "", 0),
        Subtask(0, 1, 13, 39, 30, "release", "", 0),
    )
    seg = Segmentation(rows, np.r_[np.zeros(10), np.ones(20), np.zeros(10)].astype(np.int64), 0)
    ids = {"cube": 1, "left_plate": 4, "right_plate": 5}
    named = name_targets(seg, _clip(), _frames(_clip()), ids)
    g, r = named.subtasks
    assert (g.target, g.target_id, g.held_object) == ("cube", 1, "")
    assert (r.target, r.target_id, r.held_object) == ("right_plate", 5, "cube")
    kept = Segmentation((rows[0], Subtask(0, 1, 13, 39, 30, "release", "left_plate", 4)),
                        seg.hand_state, 0)  # fmt: skip
    assert name_targets(kept, _clip(), _frames(_clip()), ids).subtasks[1].target == "left_plate"
