"""merge / split / delete-episodes on the demo dataset carry meta/rain consistently."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
from mcap_cases import leftovers, tree_digest

from dataset_tools.edit import delete_episodes, merge_datasets, split_dataset, split_indices
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from rrs.core.errors import ConfigError, DatasetError


@pytest.fixture(scope="module")
def rich(demo_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The demo dataset plus a later stage's per-episode report and lerobot subtasks."""
    root = tmp_path_factory.mktemp("rich") / "demo"
    shutil.copytree(demo_dataset, root)
    report = {"rows": [{"episode": e, "accepted": 10 + e} for e in range(3)], "K": 4}
    (root / RAIN_DIR / "rrs_report.json").write_text(json.dumps(report))
    pd.DataFrame({"subtask_index": [0, 1]}, index=pd.Index(["grasp", "release"], name="subtask")
                 ).to_parquet(root / "meta" / "subtasks.parquet")  # fmt: skip
    return root


def _tables(root: Path) -> dict[str, list[dict[str, object]]]:
    """Every RAIN episode table, rows sorted."""
    meta = read_rain_meta(root)
    report = json.loads((root / RAIN_DIR / "rrs_report.json").read_text())
    rows = {"subtasks": [s.__dict__ for s in meta.subtasks], "episodes": meta.extra["episodes"],
            "report": report["rows"]}  # fmt: skip
    return {k: sorted(v, key=lambda r: json.dumps(r, sort_keys=True)) for k, v in rows.items()}


def _renumber(tables: dict[str, list[dict[str, object]]], new_of_old: dict[int, int]
              ) -> dict[str, list[dict[str, object]]]:  # fmt: skip
    out = {k: [{**r, "episode": new_of_old[r["episode"]]} for r in v  # type: ignore[index]
               if r["episode"] in new_of_old] for k, v in tables.items()}  # fmt: skip
    return {k: sorted(v, key=lambda r: json.dumps(r, sort_keys=True)) for k, v in out.items()}


def _same_static_files(a: Path, b: Path) -> None:
    for rel in ["scene.xml", *(f"assets/{p.name}" for p in (a / RAIN_DIR / "assets").iterdir())]:
        assert (a / RAIN_DIR / rel).read_bytes() == (b / RAIN_DIR / rel).read_bytes()
    assert pd.read_parquet(a / "meta/subtasks.parquet").equals(
        pd.read_parquet(b / "meta/subtasks.parquet"))  # fmt: skip


def test_split_then_merge_gives_back_the_rain_tables(rich: Path, tmp_path: Path) -> None:
    before = tree_digest(rich)
    orig = _tables(rich)
    split_dataset(rich, {"a": [0, 2], "b": [1]}, out=tmp_path / "sp")
    assert _tables(tmp_path / "sp/a") == _renumber(orig, {0: 0, 2: 1})
    assert _tables(tmp_path / "sp/b") == _renumber(orig, {1: 0})
    s = merge_datasets([tmp_path / "sp/a", tmp_path / "sp/b"], out=tmp_path / "m")
    assert s.notes == [] and s.outputs[str(tmp_path / "m")]["episodes"] == 3
    assert _tables(tmp_path / "m") == _renumber(orig, {0: 0, 2: 1, 1: 2})
    meta, merged = read_rain_meta(rich), read_rain_meta(tmp_path / "m")
    assert (merged.objects, merged.action_space, merged.robot, merged.shapes, merged.cameras) == (
        meta.objects, meta.action_space, meta.robot, meta.shapes, meta.cameras)  # fmt: skip
    _same_static_files(rich, tmp_path / "m")
    # The frames moved with their episodes: lengths follow the renumbering.
    src, ds = open_dataset(rich), open_dataset(tmp_path / "m")
    lengths = [src.meta.episodes[e]["length"] for e in (0, 2, 1)]
    assert [ds.meta.episodes[e]["length"] for e in range(3)] == lengths
    assert all(st.end < lengths[st.episode] for st in merged.subtasks)
    assert tree_digest(rich) == before
    assert leftovers(tmp_path) == []


def test_merge_then_split_gives_back_the_original_metadata(rich: Path, tmp_path: Path) -> None:
    merge_datasets([rich, rich], out=tmp_path / "m")
    doubled = _tables(tmp_path / "m")
    assert len(doubled["subtasks"]) == 2 * len(read_rain_meta(rich).subtasks)
    split_dataset(tmp_path / "m", {"first": [0, 1, 2], "second": [3, 4, 5]}, out=tmp_path / "s")
    for name in ("first", "second"):
        part = tmp_path / "s" / name
        assert read_rain_meta(part) == read_rain_meta(rich)
        for f in ("info.json", "subtasks.json", "rrs_report.json"):
            assert json.loads((part / RAIN_DIR / f).read_text()) == json.loads(
                (rich / RAIN_DIR / f).read_text())  # fmt: skip
        _same_static_files(rich, part)
        assert open_dataset(part).num_frames == open_dataset(rich).num_frames


def test_delete_episodes_renumbers_the_rest(rich: Path, tmp_path: Path) -> None:
    s = delete_episodes(rich, [1], out=tmp_path / "d")
    assert s.outputs[str(tmp_path / "d")]["episodes"] == 2
    assert _tables(tmp_path / "d") == _renumber(_tables(rich), {0: 0, 2: 1})
    assert "meta/subtasks.parquet" in s.carried and "meta/rain/rrs_report.json" in s.carried
    _same_static_files(rich, tmp_path / "d")


def test_merge_refuses_rain_metadata_that_disagrees(rich: Path, tmp_path: Path) -> None:
    other = tmp_path / "other"
    shutil.copytree(rich, other)
    info = json.loads((other / RAIN_DIR / "info.json").read_text())
    info["objects"]["3"] = "red_block"
    (other / RAIN_DIR / "info.json").write_text(json.dumps(info))
    with pytest.raises(DatasetError, match=r"info.json.objects.3 differs.*blue_block.*red_block"):
        merge_datasets([rich, other], out=tmp_path / "m")
    assert not (tmp_path / "m").exists() and leftovers(tmp_path) == []


def test_bad_requests_are_refused_before_writing(rich: Path, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="leaves nothing"):
        delete_episodes(rich, [0, 1, 2], out=tmp_path / "d")
    with pytest.raises(ConfigError, match=r"episode\(s\) \[7\] do not exist"):
        delete_episodes(rich, [7], out=tmp_path / "d")
    with pytest.raises(ConfigError, match=r"\[1\] are in two splits"):
        split_dataset(rich, {"a": [0, 1], "b": [1, 2]}, out=tmp_path / "s")
    with pytest.raises(ConfigError, match="at least two"):
        merge_datasets([rich], out=tmp_path / "m")
    (tmp_path / "exists").mkdir()
    with pytest.raises(ConfigError, match="already exists"):
        delete_episodes(rich, [0], out=tmp_path / "exists")
    with pytest.raises(DatasetError, match="not a LeRobot dataset"):
        delete_episodes(tmp_path / "exists", [0], out=tmp_path / "d")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exists"]


def test_split_fractions() -> None:
    assert split_indices(10, {"train": 0.8, "val": 0.2}) == {"train": list(range(8)),
                                                            "val": [8, 9]}  # fmt: skip
    assert split_indices(3, {"a": 0.5, "b": 0.5}) == {"a": [0, 1], "b": [2]}
    with pytest.raises(ConfigError, match="add up"):
        split_indices(3, {"a": 0.7, "b": 0.7})
    with pytest.raises(ConfigError, match="no episodes"):
        split_indices(3, {"a": 0.9, "b": 0.1})
    with pytest.raises(ConfigError, match="every one"):
        split_indices(3, {"a": 0.5, "b": [2]})
