"""rrs info: counts, features, labels, RRS acceptance and disk size from the files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dataset_tools.info import dataset_info
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.mcap_import import ImportSummary
from dataset_tools.rain_meta import read_rain_meta


def _du(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def test_info_of_the_demo_dataset(demo_dataset: Path) -> None:
    info = dataset_info(demo_dataset)
    ds = open_dataset(demo_dataset)
    assert (info.episodes, info.frames, info.fps, info.tasks) == (3, ds.num_frames, 20, 3)
    assert info.features["label.segmentation.wrist"]["logical_shape"] == [64, 64]
    assert info.features["label.segmentation.wrist"]["shape"] == [64 * 64]
    assert info.labels == ["label.segmentation.agentview", "label.segmentation.wrist",
                           "label.sim_state"]  # fmt: skip
    assert info.rain["subtasks"] == len(read_rain_meta(demo_dataset).subtasks)
    assert info.rain["action_space"] == "ee_delta" and "scene.xml" in info.rain["files"]
    assert info.rrs is None
    assert info.disk_bytes["total"] == _du(demo_dataset)
    assert info.disk_bytes["videos"] == _du(demo_dataset / "videos")
    text = info.to_text()
    assert "episodes 3" in text and "label.sim_state" in text


def test_rrs_acceptance_counts_valid_slots(imported: tuple[Path, ImportSummary],
                                          tmp_path: Path) -> None:  # fmt: skip
    from lerobot.datasets.dataset_tools import add_features

    src = open_dataset(imported[0])
    n, k = src.num_frames, 4
    valid = (np.random.default_rng(0).random((n, k)) < 0.3).astype(np.float32)
    valid[:5] = 0.0  # a few frames without any valid slot
    ft = {"dtype": "float32", "shape": [k], "names": None}
    # lerobot's add_features takes per-frame vectors from a callable (not a 2-D array).
    add_features(src, {"label.rrs.valid": (lambda row, ep, i: valid[int(row["index"])], ft)},
                 output_dir=tmp_path / "ds")  # fmt: skip
    r = dataset_info(tmp_path / "ds").rrs
    assert r is not None
    assert (r["frames"], r["slots"]) == (n, n * k)
    assert r["frames_valid"] == int(valid.any(axis=1).sum())
    assert r["slots_valid"] == int(valid.sum())
    assert r["slot_fraction"] == valid.mean()
    assert "RRS acceptance" in dataset_info(tmp_path / "ds").to_text()
