"""The augment building blocks on small hand-made inputs."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dataset_tools.rain_meta import Subtask
from rrs.augment.frame_candidates import held_object
from rrs.augment.label_set import chunk_of
from rrs.augment.masks import overlap_fractions, pixel_counts
from rrs.augment.report import CandidateRows
from rrs.augment.settings import Workspace
from rrs.augment.shards import _rows_from_table
from rrs.candidate_types import CandidateDecision, HandState, RejectReason
from rrs.errors import ConfigError


def _png(ids: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(np.repeat(ids[..., None], 3, axis=-1)).save(buf, format="PNG")
    return buf.getvalue()


def test_pixel_counts_sum_over_views() -> None:
    a = np.zeros((4, 5), np.uint8)
    a[0, :3] = 7
    b = np.full((4, 5), 7, np.uint8)
    b[1, 1] = 2
    counts = pixel_counts([[_png(a)], [_png(b)]])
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


def test_report_rows_round_trip_through_parquet(tmp_path: Path) -> None:
    rows = CandidateRows()
    d = CandidateDecision(2, "grasp", "cube", 3, "", True, None, "")
    r = CandidateDecision(1, "release", "plate", 5, "cube", False, RejectReason.NOT_FUTURE, "x")
    rows.add(0, 4, r, reason="not_future", message="x")
    rows.add(
        0, 4, d, slot=0, junction_frame=30, junction_score=0.5, approach=np.ones((3, 7), np.float32)
    )
    rows.write(tmp_path / "r.parquet")
    from rrs.augment.report import read_report

    back = _rows_from_table(read_report(tmp_path / "r.parquet"))
    assert back.cols["reason"] == ["not_future", ""] and back.cols["accepted"] == [False, True]
    assert back.cols["approach_steps"] == [0, 3]
    np.testing.assert_array_equal(back.cols["approach"][1], np.ones(21, np.float32))
    assert back.reasons() == {"not_future": 1}
    assert np.isnan(back.cols["junction_score"][0]) and back.cols["junction_score"][1] == 0.5
    keep = [k for k in rows.cols if k != "junction_score"]  # NaN != NaN in Table.equals
    assert back.to_table().select(keep).equals(rows.to_table().select(keep))
