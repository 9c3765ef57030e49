"""lerobot's split and merge (through rrs split / rrs merge) work on an augmented dataset.

The candidate report is an episode table, so it is re-indexed with the episodes and the
label-set checks still pass on the pieces and on a reordered merge.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dataset_tools.edit import merge_datasets, split_dataset
from rrs.augment import features as F
from validators.loading import load_view
from validators.validate import ValidateConfig, validate


def test_split_and_reordered_merge_keep_valid_label_sets(augmented: Path, tmp_path: Path) -> None:
    split_dataset(augmented, {"a": [0, 1], "b": [2]}, out=tmp_path / "split")
    part = tmp_path / "split" / "b"
    report = validate(ValidateConfig(dataset=part, lerobot=False, progress=False))
    assert report.ok, report.to_text()
    merged = tmp_path / "merged"
    merge_datasets([part, tmp_path / "split" / "a"], out=merged)  # episode 2 comes first
    report = validate(ValidateConfig(dataset=merged, progress=False))
    assert report.ok, report.to_text()
    src, out = load_view(augmented), load_view(merged)
    np.testing.assert_array_equal(
        out.columns[F.CHUNK][out.episode_rows(0)], src.columns[F.CHUNK][src.episode_rows(2)]
    )
    assert out.report is not None and src.report is not None
    assert sum(out.report["accepted"]) == sum(src.report["accepted"])
