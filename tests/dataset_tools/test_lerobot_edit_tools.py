"""Our datasets survive lerobot's own edit tools: ``rrs reattach``, then validate and train.

Each of lerobot 0.4.4's ``delete_episodes``, ``split_dataset``, ``merge_datasets``,
``remove_feature`` and ``lerobot-edit-dataset`` keeps the per-frame labels (and their
statistics, segmentation's per-id ones included) but drops ``meta/rain``; ``rrs validate``
then refuses the dataset with a hint, ``rrs reattach`` re-indexes the source's metadata onto
a copy, and ``rrs validate`` passes and one step of ``rrs train`` runs on it.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from dataset_tools.edit import split_dataset as rrs_split
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from dataset_tools.segmentation import read_segmentation
from rrs.cli import main


def _tools():
    from lerobot.datasets import dataset_tools

    return dataset_tools


def _delete(src: Path, tmp: Path) -> tuple[Path, list[Path]]:
    out = tmp / "deleted"
    _tools().delete_episodes(open_dataset(src), [1], output_dir=out, repo_id="t/deleted")
    return out, [src]


def _split(src: Path, tmp: Path) -> tuple[Path, list[Path]]:
    _tools().split_dataset(open_dataset(src), {"a": [0, 2], "b": [1]}, output_dir=tmp / "split")
    return tmp / "split" / "a", [src]


def _merge(src: Path, tmp: Path) -> tuple[Path, list[Path]]:
    rrs_split(src, {"x": [2], "y": [0, 1]}, out=tmp / "parts")  # two RAIN datasets
    parts = [tmp / "parts" / "x", tmp / "parts" / "y"]
    out = tmp / "merged"
    _tools().merge_datasets([open_dataset(p) for p in parts], "t/merged", output_dir=out)
    return out, parts


def _remove(src: Path, tmp: Path) -> tuple[Path, list[Path]]:
    out = tmp / "removed"
    _tools().remove_feature(open_dataset(src), "label.sim_state", output_dir=out, repo_id="t/r")
    return out, [src]


def _edit_cli(src: Path, tmp: Path) -> tuple[Path, list[Path]]:
    """``lerobot-edit-dataset --operation.type delete_episodes``, in process."""
    from lerobot.scripts.lerobot_edit_dataset import (
        DeleteEpisodesConfig,
        EditDatasetConfig,
        handle_delete_episodes,
    )

    root = tmp / "copy"
    shutil.copytree(src, root)  # lerobot writes <root>/<new_repo_id>, inside the source
    cfg = EditDatasetConfig(repo_id="local/copy", root=str(root), new_repo_id="t/edited",
                            operation=DeleteEpisodesConfig(episode_indices=[0]))  # fmt: skip
    handle_delete_episodes(cfg)
    return root / "t" / "edited", [src]


OPS: dict[str, Callable[[Path, Path], tuple[Path, list[Path]]]] = {
    "delete_episodes": _delete,
    "split_dataset": _split,
    "merge_datasets": _merge,
    "remove_feature": _remove,
    "lerobot-edit-dataset": _edit_cli,
}


@pytest.mark.slow
@pytest.mark.parametrize("op", list(OPS))
def test_edit_then_reattach_validates_and_trains(
    op: str, augmented: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    edited, sources = OPS[op](augmented, tmp_path)
    assert not (edited / RAIN_DIR).exists()  # what lerobot's tools do
    assert main(["validate", str(edited)]) == 2
    assert "rrs reattach" in capsys.readouterr().err
    if op == "delete_episodes":  # copying meta/rain back by hand: the tables no longer match
        by_hand = tmp_path / "by_hand"
        shutil.copytree(edited, by_hand)
        shutil.copytree(sources[0] / RAIN_DIR, by_hand / RAIN_DIR)
        assert main(["validate", str(by_hand)]) == 2
    fixed = tmp_path / "fixed"
    argv = ["reattach", str(edited), "--out", str(fixed)]
    assert main(argv + [a for s in sources for a in ("--source", str(s))]) == 0
    assert main(["validate", str(fixed)]) == 0, capsys.readouterr().out
    ds, meta = open_dataset(fixed), read_rain_meta(fixed)
    assert {s.episode for s in meta.subtasks} == set(range(ds.meta.total_episodes))
    stats = ds.meta.stats["label.segmentation.agentview"]  # per-id coverage, aggregated
    np.testing.assert_allclose(
        stats["mean"][1], (read_segmentation(fixed, "agentview") == 1).mean(), rtol=1e-6
    )
    run = tmp_path / "run"
    train = ["train", str(fixed), "--preset", "rain-tiny", "--random-encoder", "--out", str(run),
             "--stage1-steps", "1", "--stage2-steps", "0", "--num-workers", "0"]  # fmt: skip
    assert main(train) == 0
    assert any(run.rglob("*.safetensors"))
