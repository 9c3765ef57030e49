"""Byte-identical output for any worker count and for shards + merge; atomic output."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

import dataset_tools.stats
from rrs.augment import AugmentConfig, ShardSpec, augment
from rrs.cli.augment import annotate_then_augment
from rrs.core.errors import ConfigError, DatasetError


def tree(root: Path) -> dict[str, str]:
    """Relative path -> SHA-256 of every file under ``root``."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def test_interrupted_run_leaves_nothing_and_rerun_matches_one_worker(
    labelled: Path, augmented: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "dst"

    def interrupt(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt  # Ctrl-C while the statistics are written

    with monkeypatch.context() as m:
        m.setattr(dataset_tools.stats, "write_episode_stats", interrupt)
        with pytest.raises(KeyboardInterrupt):
            augment(AugmentConfig(src=labelled, out=out, workers=2, progress=False))
    assert list(tmp_path.iterdir()) == []  # no DST, no temporary sibling
    summary = augment(AugmentConfig(src=labelled, out=out, workers=2, progress=False))
    assert summary.accepted > 100
    assert tree(out) == tree(augmented)  # 2 workers == 1 worker, byte for byte


def test_shards_merge_into_the_same_bytes(labelled: Path, augmented: Path, tmp_path: Path) -> None:
    shards = []
    for i in range(2):
        cfg = AugmentConfig(
            src=labelled, out=tmp_path / f"s{i}", shard=ShardSpec(i, 2), progress=False
        )
        summary = augment(cfg)
        assert summary.shard == f"{i}/2"
        shards.append(tmp_path / f"s{i}")
    with pytest.raises(DatasetError, match="cover every episode"):
        augment(AugmentConfig(src=labelled, out=tmp_path / "bad", progress=False), merge=shards[:1])
    assert not (tmp_path / "bad").exists()
    merged = tmp_path / "merged"
    augment(AugmentConfig(src=labelled, out=merged, progress=False), merge=shards)
    assert tree(merged) == tree(augmented)


def test_other_settings_do_not_merge(labelled: Path, tmp_path: Path) -> None:
    s0 = tmp_path / "s0"
    augment(AugmentConfig(src=labelled, out=s0, shard=ShardSpec(0, 2), seed=1, progress=False))
    with pytest.raises(DatasetError, match="other settings"):
        augment(AugmentConfig(src=labelled, out=tmp_path / "m", progress=False), merge=[s0])


def test_shard_ranges_split_contiguously() -> None:
    items = list(range(10))
    parts = [ShardSpec(i, 3).select(items) for i in range(3)]
    assert parts == [[0, 1, 2], [3, 4, 5], [6, 7, 8, 9]]
    assert ShardSpec.parse("2/5") == ShardSpec(2, 5)
    for bad in ("5/5", "1-4", "a/b", "-1/3"):
        with pytest.raises(ConfigError):
            ShardSpec.parse(bad)


def test_unlabelled_source_is_annotated_first(
    demo_dataset: Path, augmented: Path, tmp_path: Path
) -> None:
    """SRC without labels goes through rrs annotate's code: the same bytes as doing it by hand."""
    out = tmp_path / "dst"
    with pytest.raises(DatasetError, match="has no labels"):  # the pipeline never annotates
        augment(AugmentConfig(src=demo_dataset, out=out, progress=False))
    cfg = AugmentConfig(src=demo_dataset, out=out, progress=False)
    summary = annotate_then_augment(cfg, registry="tabletop")
    assert summary.annotated and summary.src == str(demo_dataset)
    assert summary.seconds["total"] >= summary.seconds["annotate"] > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dst"]  # the labelled copy is gone
    assert tree(out) == tree(augmented)
    with pytest.raises(ConfigError, match="before sharding"):  # shards must share one labelling
        annotate_then_augment(
            AugmentConfig(src=demo_dataset, shard=ShardSpec(0, 2), progress=False),
            registry="tabletop",
        )
