"""The written dataset: lerobot loads it and edits it, SRC stays untouched, same bytes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from annotator_cases import Annotated, tree_hashes

from dataset_tools import schema
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from rrs.cli import main

LABELS = [f.name for f in schema.frame_label_features(7)]


def test_src_is_byte_identical_after_annotation(annotated: Annotated) -> None:
    assert tree_hashes(annotated.src) == annotated.src_hashes


def test_videos_are_copied_not_reencoded(annotated: Annotated) -> None:
    src, out = tree_hashes(annotated.src), tree_hashes(annotated.out)
    videos = [k for k in src if k.startswith("videos/")]
    assert videos and all(out[k] == src[k] for k in videos)


def test_dst_loads_with_labels_stats_and_meta(annotated: Annotated) -> None:
    ds = open_dataset(annotated.out)
    item = ds[100]
    assert tuple(item["label.plan"].shape) == (24,) and tuple(item["label.action_chunk"].shape) == (
        112,
    )
    assert item["label.subtask"].dtype.is_floating_point is False
    for key in LABELS:
        assert key in ds.meta.stats, key
        assert ds.meta.stats[key]["count"][0] == ds.meta.total_frames
    table = pq.read_table(next((annotated.out / "meta/episodes").glob("*/*.parquet")))
    assert all(f"stats/{k}/mean" in table.column_names for k in LABELS)
    meta = read_rain_meta(annotated.out)
    assert meta.shapes["label.plan"] == [8, 3] and meta.shapes["label.action_chunk"] == [16, 7]
    assert meta.label_params["H"] == 16 and meta.label_params["completion_window"] == 0.45
    assert (annotated.out / "meta/rain/scene.xml").is_file()


def test_lerobot_split_merge_and_delete_work_on_dst(annotated: Annotated, tmp_path: Path) -> None:
    from lerobot.datasets.dataset_tools import delete_episodes, merge_datasets, split_dataset

    ds = open_dataset(annotated.out)
    split_dataset(ds, {"a": [0, 2], "b": [1]}, output_dir=tmp_path / "split")
    a, b = open_dataset(tmp_path / "split/a"), open_dataset(tmp_path / "split/b")
    merge_datasets([a, b], output_repo_id="test/merged", output_dir=tmp_path / "merged")
    merged = open_dataset(tmp_path / "merged")
    assert merged.meta.total_frames == ds.meta.total_frames
    np.testing.assert_allclose(
        merged.meta.stats["label.distance"]["mean"], ds.meta.stats["label.distance"]["mean"]
    )
    first_b = int(merged.meta.episodes[2]["dataset_from_index"])
    row = merged.hf_dataset.with_format("numpy")[first_b]
    src_row = ds.hf_dataset.with_format("numpy")[int(ds.meta.episodes[1]["dataset_from_index"])]
    np.testing.assert_array_equal(row["label.plan"], src_row["label.plan"])
    kept = delete_episodes(ds, [1], output_dir=tmp_path / "deleted")
    assert kept.meta.total_episodes == 2
    assert open_dataset(tmp_path / "deleted").meta.stats["label.plan"]["count"][0] == len(kept)


def test_cli_gives_the_same_bytes_and_writes_the_summary(
    annotated: Annotated, tmp_path: Path
) -> None:
    out, js = tmp_path / "again", tmp_path / "summary.json"
    rc = main(
        [
            "annotate",
            str(annotated.src),
            "--out",
            str(out),
            "--registry",
            "tabletop",
            "--quiet",
            "--json",
            str(js),
        ]
    )
    assert rc == 0
    assert tree_hashes(out) == tree_hashes(annotated.out)
    summary = json.loads(js.read_text())
    # every frame of the source is labelled (its count comes from this machine's physics,
    # so it is read from the source, not written down from another machine)
    frames = read_lerobot_info(annotated.src).total_frames
    assert summary["frames"] == frames > 0 and summary["boundary"]["max_end_error"] == 0
    assert summary["action_types"] == {"grasp": 4, "release": 4, "close": 1}
