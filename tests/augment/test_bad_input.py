"""Bad input gets a clear error naming the problem, and nothing is written."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from rrs.augment import AugmentConfig, augment
from rrs.cli import main
from rrs.core.errors import ConfigError, DatasetError


def _copy(src: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "src"
    shutil.copytree(src, dst)
    return dst


def _fixed_list(values: np.ndarray) -> pa.Array:
    flat = pa.array(values.ravel(), pa.float32())
    return pa.FixedSizeListArray.from_arrays(flat, values.shape[1])


def _nothing_written(tmp_path: Path) -> None:
    assert sorted(p.name for p in tmp_path.iterdir()) == ["src"]


def test_unlabelled_dataset_without_gripper_events(
    demo_dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = _copy(demo_dataset, tmp_path)
    path = next((src / "data").rglob("*.parquet"))
    table = pq.read_table(path)
    i = table.column_names.index("action")
    actions = np.asarray(table.column(i).combine_chunks().flatten()).reshape(-1, 7).copy()
    actions[:, 6] = -1.0  # the gripper is never commanded closed
    table = table.set_column(i, "action", _fixed_list(actions))
    j = table.column_names.index("observation.state")
    state = np.asarray(table.column(j).combine_chunks().flatten()).reshape(-1, 8).copy()
    state[:, 7] = 0.08  # the fingers never move
    pq.write_table(table.set_column(j, "observation.state", _fixed_list(state)), path)
    (src / "meta/rain/subtasks.json").unlink()
    assert main(["augment", str(src), "--quiet"]) == 2  # annotates first, which fails
    assert "episode 0: no gripper events" in capsys.readouterr().err
    _nothing_written(tmp_path)


def test_corrupt_parquet(labelled: Path, tmp_path: Path) -> None:
    src = _copy(labelled, tmp_path)
    path = next((src / "data").rglob("*.parquet"))
    path.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(DatasetError, match=r"file-000\.parquet"):
        augment(AugmentConfig(src=src, progress=False))
    _nothing_written(tmp_path)


def test_missing_video(labelled: Path, tmp_path: Path) -> None:
    src = _copy(labelled, tmp_path)
    video = next((src / "videos").rglob("*.mp4"))
    video.unlink()
    with pytest.raises(DatasetError, match=r"videos/.*\.mp4 is missing"):
        augment(AugmentConfig(src=src, progress=False))
    _nothing_written(tmp_path)


def test_unknown_action_type(labelled: Path, tmp_path: Path) -> None:
    src = _copy(labelled, tmp_path)
    path = src / "meta/rain/subtasks.json"
    rows = json.loads(path.read_text())
    rows[1]["action_type"] = "push"
    path.write_text(json.dumps(rows))
    with pytest.raises(DatasetError, match="'push' is unknown; choose one of: grasp, release"):
        augment(AugmentConfig(src=src, progress=False))
    _nothing_written(tmp_path)


def test_refuses_to_overwrite_and_to_write_into_the_source(augmented: Path, labelled: Path) -> None:
    before = sorted(p.name for p in augmented.iterdir())
    with pytest.raises(ConfigError, match="--overwrite"):
        augment(AugmentConfig(src=labelled, out=augmented, progress=False))
    with pytest.raises(ConfigError, match="source dataset"):
        AugmentConfig(src=labelled, out=labelled)
    assert sorted(p.name for p in augmented.iterdir()) == before


def test_bad_options() -> None:
    with pytest.raises(ConfigError, match="choose one of"):
        AugmentConfig(src=Path("x"), method="spline")
    with pytest.raises(ConfigError, match="max_candidates"):
        AugmentConfig(src=Path("x"), max_candidates=0)
    assert main(["augment", "x", "--speed", "0.3"]) == 2  # --acceleration missing


def test_a_labelled_dataset_missing_one_label_is_refused(
    labelled: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``label.completion`` removed with lerobot's own tool (data and meta/info.json), the
    RAIN metadata put back with ``rrs reattach``: augment names the label, exits 2 and
    writes nothing (it used to write label sets without completion labels)."""
    from lerobot.datasets.dataset_tools import remove_feature

    from dataset_tools.lerobot_io import open_dataset

    removed, src = tmp_path / "removed", tmp_path / "src"
    remove_feature(open_dataset(labelled), "label.completion", output_dir=removed,
                   repo_id="t/removed")  # fmt: skip
    assert main(["reattach", str(removed), "--source", str(labelled), "--out", str(src)]) == 0
    capsys.readouterr()
    assert main(["augment", str(src), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "without label.completion" in err and "rrs annotate" in err, err
    assert not (tmp_path / "out").exists()
