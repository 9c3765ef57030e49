"""The pyarrow/PyAV reading of a dataset against lerobot's ``LeRobotDataset``, which reads
the same files: features, frame rate, episode rows, columns, video frames."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from annotators.frames import episode_frames
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.local_dataset import LocalDataset
from rrs.core.errors import DatasetError


def test_what_lerobot_reads(demo_dataset: Path) -> None:
    ours, ref = LocalDataset.open(demo_dataset), open_dataset(demo_dataset)
    assert ours.features == ref.meta.features
    assert ours.fps == ref.meta.fps
    assert len(ours.episodes) == ref.meta.total_episodes
    for row in ours.episodes:
        theirs = ref.meta.episodes[int(row["episode_index"])]
        for key in ("length", "dataset_from_index", "dataset_to_index", "tasks"):
            assert row[key] == theirs[key]
    keys = ["observation.state", "action", "episode_index"]
    cols = ours.columns(keys)
    table = ref.hf_dataset.select_columns(keys).with_format("numpy")[:]
    for k in keys:
        assert np.array_equal(cols[k], np.asarray(table[k])), k
    last = ours.episodes[-1]
    a, b = int(last["dataset_from_index"]), int(last["dataset_to_index"])
    sim = ref.hf_dataset.select_columns(["label.sim_state"]).with_format("numpy")[a:b]
    got = ours.episode_column(int(last["episode_index"]), "label.sim_state")
    assert got.dtype == np.float64  # as stored; lerobot's NumPy format gives float32
    np.testing.assert_allclose(got, np.asarray(sim["label.sim_state"]), rtol=1e-6, atol=1e-6)


def test_frames_are_the_same_either_way(demo_dataset: Path) -> None:
    ours, ref = LocalDataset.open(demo_dataset), open_dataset(demo_dataset)
    for episode in (0, 2):
        assert np.array_equal(episode_frames(ours, episode, "agentview"),
                              episode_frames(ref, episode, "agentview"))  # fmt: skip


def test_an_unknown_episode_is_named(demo_dataset: Path) -> None:
    with pytest.raises(DatasetError, match="no episode 7"):
        LocalDataset.open(demo_dataset).episode(7)
