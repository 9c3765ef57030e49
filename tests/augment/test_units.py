"""The augment building blocks on small hand-made inputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dataset_tools.candidate_report import CandidateRows, read_report
from dataset_tools.mask_stats import overlap_fractions, pixel_counts
from dataset_tools.rain_meta import Subtask
from rrs.augment.frame_candidates import held_object
from rrs.augment.label_set import chunk_of
from rrs.augment.workspace import Workspace
from rrs.core.candidate_types import CandidateDecision, HandState, RejectReason
from rrs.core.errors import ConfigError


def test_pixel_counts_sum_over_views() -> None:
    a = np.zeros((4, 5), np.uint8)
    a[0, :3] = 7
    b = np.full((4, 5), 7, np.uint8)
    b[1, 1] = 2
    counts = pixel_counts([a[None], b[None]])
    assert counts.shape == (1, 256)
    assert counts[0, 7] == 3 + 19 and counts[0, 2] == 1 and counts[0].sum() == 40
    assert overlap_fractions(counts[0], 7) == {7: 1.0}  # instance maps never share pixels
    assert overlap_fractions(counts[0], 9) == {}


def test_chunk_pads_past_the_trajectory_end() -> None:
    actions = np.arange(10 * 7, dtype=float).reshape(10, 7)
    chunk, pad = chunk_of(actions, 16)
    np.testing.assert_array_equal(chunk[:10], actions)
    np.testing.assert_array_equal(chunk[10:], np.repeat(actions[-1:], 6, axis=0))
    np.testing.assert_array_equal(pad, [0] * 10 + [1] * 6)


def test_held_object_follows_the_grasp() -> None:
    grasp = Subtask(0, 0, 0, 20, 15, "grasp", "cube", 3)
    release = Subtask(0, 1, 21, 40, 35, "release", "plate", 5, held_object="cube")
    assert held_object(grasp, HandState.EMPTY) == ""
    assert held_object(grasp, HandState.HOLDING) == "cube"  # after the gripper closed
    assert held_object(release, HandState.HOLDING) == "cube"
    assert held_object(release, HandState.EMPTY) == ""  # after the release


def test_workspace_distance_outside() -> None:
    w = Workspace.from_positions(np.array([[0.0, 0, 0], [1, 1, 1]]), 0.1)
    assert w.outside(np.array([[0.5, 0.5, 0.5]])) == 0.0
    assert w.outside(np.array([[1.3, 0.5, 0.5]])) == pytest.approx(0.2)
    with pytest.raises(ConfigError):
        Workspace((0, 0, 0), (1, 0, 1))


def test_report_rows_round_trip_through_the_episode_table(tmp_path: Path) -> None:
    rows = CandidateRows()
    d = CandidateDecision(2, "grasp", "cube", 3, "", True, None, "")
    r = CandidateDecision(1, "release", "plate", 5, "cube", False, RejectReason.NOT_FUTURE, "x")
    rows.add(0, 4, r, reason="not_future", message="x")
    rows.add(0, 4, d, slot=0, junction_frame=30, junction_score=0.5,
             approach=np.full((3, 7), 0.1, np.float32))  # fmt: skip
    rows.add(2, 0, r, reason="not_future", message="y")
    path = tmp_path / "r.json"
    rows.write(path)
    docs = json.loads(path.read_text())
    assert [d["episode"] for d in docs] == [0, 2]  # one object per episode: rain_carry re-indexes
    assert docs[0]["junction_score"] == [None, 0.5]
    back = read_report(path)
    assert back.cols["episode"] == [0, 0, 2] and back.cols["accepted"] == [False, True, False]
    assert back.cols["approach_steps"] == [0, 3, 0]
    np.testing.assert_array_equal(back.cols["approach"][1], np.full(21, 0.1, np.float32))
    assert np.isnan(back.cols["junction_score"][0])
    assert back.reasons() == {"not_future": 2}
    back.write(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == path.read_bytes()
