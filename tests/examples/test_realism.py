"""``rrs validate --realism``: label-set paths against the scripted demonstrator's."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from examples.realism import compare_paths, realism, resample
from rrs.cli import main
from rrs.core.errors import DatasetError


def test_resample_spaces_points_evenly_in_arc_length():
    path = np.array([[0.0, 0, 0], [0.1, 0, 0], [0.1, 0.3, 0]])  # 0.1 m, then 0.3 m
    pts = resample(path, 5)
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    np.testing.assert_allclose(steps, 0.1, atol=1e-12)
    np.testing.assert_allclose(pts[[0, -1]], path[[0, -1]])
    assert np.all(resample(np.zeros((3, 3)), 4) == 0)  # a path that stands still


def test_paths_compare_by_geometry_not_by_vertex_count():
    line = np.linspace([0, 0, 0], [0.2, 0, 0], 3)
    dense = np.linspace([0, 0, 0], [0.2, 0, 0], 40)
    assert compare_paths(line, dense) == pytest.approx((0.0, 0.0), abs=1e-12)
    mean, peak = compare_paths(line, dense + [0, 0.03, 0])  # 3 cm to the side
    assert (mean, peak) == pytest.approx((0.03, 0.03))
    bow = np.array([[0, 0, 0], [0.1, 0.05, 0], [0.2, 0, 0]])  # 5 cm off at the middle
    assert compare_paths(line, bow)[1] == pytest.approx(0.05, abs=0.005)


@pytest.mark.slow
def test_label_sets_end_where_the_demonstrator_interacts(augmented: Path, tmp_path: Path):
    """From each label set's own simulator state the demonstrator does the same subtask;
    both end at the same interaction point (the plan's last waypoint is its target's)."""
    samples = realism(augmented, 9)
    assert len(samples) == 9 and {s.action_type for s in samples} == {"grasp", "release",
                                                                        "close"}  # fmt: skip
    assert all(not s.error for s in samples), [s.error for s in samples]
    for s in samples:
        assert s.method == "rrs" and 0 <= s.mean_m <= s.max_m < 0.25, s
        assert s.end_m < 0.02, s  # 2 cm: the release height above a plate may differ a bit
        assert 0.3 < s.duration_ratio < 3.0, s
    summary = tmp_path / "validate.json"
    assert main(["validate", str(augmented), "--realism", "3", "--quiet", "--json",
                 str(summary)]) == 0  # fmt: skip
    table = json.loads(summary.read_text())["realism"]["table"]
    assert table["method=rrs"]["samples"] == 3 and table["method=rrs"]["failed"] == 0


@pytest.mark.slow
def test_a_dataset_without_label_sets_is_refused(labelled: Path):
    with pytest.raises(DatasetError, match="no label sets"):
        realism(labelled, 3)
