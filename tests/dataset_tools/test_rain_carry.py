"""Re-indexing and merging the episode tables under meta/rain (no lerobot involved)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from dataset_tools.rain_carry import carry_merge, carry_subset, is_episode_table
from rrs.core.errors import DatasetError


def _root(tmp: Path, name: str, files: dict[str, object]) -> Path:
    root = tmp / name
    for rel, data in files.items():
        p = root / "meta" / "rain" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(data)) if rel.endswith(".json") else p.write_text(str(data))
    return root


def _load(root: Path, rel: str) -> object:
    return json.loads((root / "meta" / "rain" / rel).read_text())


REPORT = {"rows": [{"episode": 0, "n": 5}, {"episode": 2, "n": 7}, {"episode": 1, "n": 1}],
          "nested": {"per_episode": [{"episode": 1, "k": "a"}]}, "version": 3}  # fmt: skip


def test_episode_tables_are_recognised() -> None:
    assert is_episode_table([{"episode": 0}, {"episode": 3, "x": 1}])
    assert not is_episode_table([])
    assert not is_episode_table([{"episode": 0}, {"frame": 3}])
    assert not is_episode_table([{"episode": True}])
    assert not is_episode_table({"episode": 0})


def test_subset_keeps_and_renumbers_every_table(tmp_path: Path) -> None:
    src = _root(tmp_path, "src", {"rrs_report.json": REPORT, "sub/rows.json": REPORT["rows"],
                                  "scene.xml": "<mujoco/>"})  # fmt: skip
    rep = carry_subset(src, tmp_path / "dst", {2: 0, 1: 1})
    got = _load(tmp_path / "dst", "rrs_report.json")
    assert got == {"rows": [{"episode": 0, "n": 7}, {"episode": 1, "n": 1}],
                   "nested": {"per_episode": [{"episode": 1, "k": "a"}]}, "version": 3}  # fmt: skip
    assert _load(tmp_path / "dst", "sub/rows.json") == got["rows"]
    assert (tmp_path / "dst/meta/rain/scene.xml").read_text() == "<mujoco/>"
    assert sorted(rep.tables) == [
        "meta/rain/rrs_report.json.nested.per_episode",
        "meta/rain/rrs_report.json.rows",
        "meta/rain/sub/rows.json",
    ]


def test_merge_offsets_tables_and_reports_conflicts(tmp_path: Path) -> None:
    info = {"action_types": ["grasp"], "extra": {"seed": 1, "episodes": [{"episode": 0}]}}
    a = _root(tmp_path, "a", {"info.json": info, "rrs_report.json": REPORT})
    b_report = {**REPORT, "version": 4}
    info_b = {**info, "extra": {"seed": 2, "episodes": [{"episode": 0}, {"episode": 1}]}}
    b = _root(tmp_path, "b", {"info.json": info_b, "rrs_report.json": b_report,
                              "only_b.json": [{"episode": 1, "v": 1}]})  # fmt: skip
    assert carry_merge([a, b], None, [0, 3], subtask_indexed=False).files  # check only
    assert not (tmp_path / "m").exists()
    rep = carry_merge([a, b], tmp_path / "m", [0, 3], subtask_indexed=False)
    m = tmp_path / "m"
    assert _load(m, "info.json") == {"action_types": ["grasp"], "extra": {
        "seed": 1, "episodes": [{"episode": 0}, {"episode": 3}, {"episode": 4}]}}  # fmt: skip
    got = _load(m, "rrs_report.json")
    assert [r["episode"] for r in got["rows"]] == [0, 2, 1, 3, 5, 4]  # type: ignore[index]
    assert got["version"] == 3  # type: ignore[index]
    assert _load(m, "only_b.json") == [{"episode": 4, "v": 1}]
    assert rep.notes == ["meta/rain/info.json.extra.seed differs between the datasets; kept "
                         "the first one's", "meta/rain/rrs_report.json.version differs between "
                         "the datasets; kept the first one's"]  # fmt: skip


def test_merge_refuses_what_would_change_meaning(tmp_path: Path) -> None:
    a = _root(tmp_path, "a", {"info.json": {"action_types": ["grasp"]}, "scene.xml": "<a/>"})
    b = _root(tmp_path, "b", {"info.json": {"action_types": ["open"]}, "scene.xml": "<a/>"})
    c = _root(tmp_path, "c", {"info.json": {"action_types": ["grasp"]}, "scene.xml": "<c/>"})
    with pytest.raises(DatasetError, match=r"info.json.action_types differs.*'grasp'.*'open'"):
        carry_merge([a, b], None, [0, 1], subtask_indexed=False)
    with pytest.raises(DatasetError, match="scene.xml differs"):
        carry_merge([a, c], None, [0, 1], subtask_indexed=False)


def test_subtask_vocabularies(tmp_path: Path) -> None:
    roots = []
    for name, subtasks in (("a", ["grasp cup", "place cup"]), ("b", ["grasp cup", "open"])):
        root = _root(tmp_path, name, {"info.json": {}})
        df = pd.DataFrame({"subtask_index": range(len(subtasks))},
                          index=pd.Index(subtasks, name="subtask"))  # fmt: skip
        df.to_parquet(root / "meta" / "subtasks.parquet")
        roots.append(root)
    with pytest.raises(DatasetError, match="subtasks.parquet differs"):
        carry_merge(roots, None, [0, 1], subtask_indexed=True)
    carry_merge(roots, tmp_path / "m", [0, 1], subtask_indexed=False)
    got = pd.read_parquet(tmp_path / "m" / "meta" / "subtasks.parquet")
    assert list(got.index) == ["grasp cup", "place cup", "open"]
    assert list(got["subtask_index"]) == [0, 1, 2]
    carry_merge([roots[0], roots[0]], tmp_path / "m2", [0, 1], subtask_indexed=True)
    assert pd.read_parquet(tmp_path / "m2" / "meta" / "subtasks.parquet").equals(
        pd.read_parquet(roots[0] / "meta" / "subtasks.parquet"))  # fmt: skip
