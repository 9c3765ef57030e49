"""Synchronisation primitives and marker windows against hand-built stamps."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dataset_tools.markers import Window, marker_windows
from dataset_tools.sync import (
    NS,
    interpolate,
    interpolate_pose,
    nearest_within,
    reference_frames,
)
from rrs.core.errors import DatasetError

P30 = round(NS / 30)


def _ref(stamps: np.ndarray, fps: int = 30, tol: float = 0.5) -> tuple[np.ndarray, int]:
    period = round(NS / fps)
    return reference_frames(stamps, start_ns=int(stamps[0]), end_ns=int(stamps[-1]),
                            period_ns=period, tol_ns=round(tol * period))  # fmt: skip


def test_gap_in_the_reference_drops_one_slot_per_missing_image() -> None:
    stamps = np.arange(60, dtype=np.int64) * P30
    kept = np.delete(stamps, np.arange(10, 17))
    idx, dropped = _ref(kept)
    assert dropped == 7
    np.testing.assert_array_equal(idx, np.arange(kept.size))


def test_frames_follow_a_drifting_camera_without_drops() -> None:
    # 29.97 Hz against fps 30: a fixed 30 Hz grid would be a whole period off after 33 s.
    stamps = np.round(np.arange(2000) * NS / 29.97).astype(np.int64)
    idx, dropped = _ref(stamps)
    assert dropped == 0
    np.testing.assert_array_equal(idx, np.arange(2000))


def test_a_faster_camera_is_decimated_to_the_dataset_rate() -> None:
    rng = np.random.default_rng(0)
    stamps = np.arange(120) * round(NS / 60) + rng.integers(-2_000_000, 2_000_000, 120)
    idx, dropped = _ref(np.sort(stamps).astype(np.int64), fps=30, tol=0.25)
    assert dropped == 0
    np.testing.assert_array_equal(idx, np.arange(0, 120, 2))


def test_window_limits_the_frames() -> None:
    stamps = np.arange(30, dtype=np.int64) * P30
    idx, _ = reference_frames(stamps, start_ns=5 * P30 - 10, end_ns=9 * P30 + 10,
                              period_ns=P30, tol_ns=P30 // 2)  # fmt: skip
    np.testing.assert_array_equal(idx, [5, 6, 7, 8, 9])


def test_nearest_within_tolerance() -> None:
    stamps = np.array([0, 100, 200, 300], np.int64)
    got = nearest_within(stamps, np.array([-20, 40, 60, 149, 151, 330, 400]), 30)
    np.testing.assert_array_equal(got, [0, -1, -1, -1, -1, 3, -1])
    got = nearest_within(stamps, np.array([-20, 40, 60, 149, 151, 330]), 60)
    np.testing.assert_array_equal(got, [0, 0, 1, 1, 2, 3])


def test_linear_interpolation_is_exact_on_a_line_and_flags_gaps() -> None:
    stamps = np.array([0, 10, 20, 60, 70], np.int64)
    values = np.stack([3.0 * stamps + 1.0, -stamps.astype(float)], axis=1)
    query = np.array([0, 5, 15, 40, 65, 70, 75, -1])
    out, ok = interpolate(stamps, values, query, max_gap_ns=15)
    np.testing.assert_array_equal(ok, [True, True, True, False, True, True, False, False])
    np.testing.assert_allclose(out[ok], np.stack([3.0 * query + 1, -query], 1)[ok])
    # A query on a stamp needs no partner, even across a gap.
    out, ok = interpolate(stamps, values, np.array([20, 60]), max_gap_ns=15)
    assert ok.all() and np.allclose(out[:, 0], [61, 181])


def test_pose_interpolation_slerps_the_orientation() -> None:
    r0, r1 = Rotation.from_rotvec([0, 0, 0.2]), Rotation.from_rotvec([0, 0, 1.2])
    q1 = -r1.as_quat()  # the other sign of the same rotation
    poses = np.array([[0, 0, 0, *r0.as_quat()], [1, 2, 3, *q1]])
    out, ok = interpolate_pose(np.array([0, 100], np.int64), poses, np.array([25, 50]), 200)
    assert ok.all()
    np.testing.assert_allclose(out[:, :3], [[0.25, 0.5, 0.75], [0.5, 1.0, 1.5]])
    angles = Rotation.from_quat(out[:, 3:]).as_rotvec()[:, 2]
    np.testing.assert_allclose(angles, [0.45, 0.7], atol=1e-12)
    assert (out[:, 6] >= 0).all()


def test_marker_windows() -> None:
    stamps = np.array([10, 50, 60, 90, 95, 120], np.int64)
    texts = ["start: pour the water", "stop", "stop", "start", "start:wipe", "stop"]
    got = marker_windows(stamps, texts, start="start", stop="stop", bag_end_ns=200, where="b")
    assert got == [Window(10, 50, "pour the water"), Window(90, 94, ""), Window(95, 120, "wipe")]
    got = marker_windows(stamps[:1], texts[:1], start="start", stop="stop", bag_end_ns=200,
                         where="b")  # fmt: skip
    assert got == [Window(10, 200, "pour the water")]


@pytest.mark.parametrize("texts", [["begin"], ["stop"]])
def test_marker_errors(texts: list[str]) -> None:
    with pytest.raises(DatasetError, match="marker|opens"):
        marker_windows(np.arange(len(texts), dtype=np.int64), texts, start="start",
                       stop="stop", bag_end_ns=10, where="b")  # fmt: skip
