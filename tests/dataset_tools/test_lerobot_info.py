"""The one reader of ``meta/info.json``: typed, checked, and in agreement with lerobot's own."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import DatasetWriter, open_dataset
from rrs.core.errors import DatasetError

FEATURES = {
    "observation.images.cam": {"dtype": "video", "shape": (64, 64, 3),
                               "names": ["height", "width", "channels"]},
    "observation.state": {"dtype": "float32", "shape": (3,), "names": ["a", "b", "c"]},
    "action": {"dtype": "float32", "shape": (3,), "names": None},
}  # fmt: skip


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two episodes (4 and 3 frames) written by lerobot, with one video camera."""
    root = tmp_path_factory.mktemp("info") / "ds"
    with DatasetWriter(root, fps=15, features=FEATURES) as w:
        for n in (4, 3):
            w.add_episode(({"observation.images.cam": np.zeros((64, 64, 3), np.uint8),
                            "observation.state": np.full(3, t, np.float32),
                            "action": np.zeros(3, np.float32)} for t in range(n)),
                          "task")  # fmt: skip
    return root


def test_the_typed_info_agrees_with_lerobots_own_metadata(dataset: Path) -> None:
    info, meta = read_lerobot_info(dataset), open_dataset(dataset).meta
    assert info.fps == meta.fps == 15 and info.codebase_version.startswith("v3")
    assert (info.total_episodes, info.total_frames) == (meta.total_episodes, 7)
    assert list(info.features) == list(meta.features)
    for key, ft in meta.features.items():
        assert info.features[key].dtype == ft["dtype"], key
        assert info.features[key].shape == tuple(ft["shape"]), key
    assert info.video_keys == list(meta.video_keys) == ["observation.images.cam"]
    assert info.features["observation.state"].names == ("a", "b", "c")
    assert info.features["action"].names == () and info.features["action"].size == 3
    row = open_dataset(dataset).meta.episodes[0]
    cam = "observation.images.cam"
    rel = info.video_file(cam, row[f"videos/{cam}/chunk_index"], row[f"videos/{cam}/file_index"])
    assert (dataset / rel).is_file()
    assert (dataset / info.data_file(row["data/chunk_index"], row["data/file_index"])).is_file()


def test_writers_get_a_copy_and_an_unknown_feature_is_named(dataset: Path) -> None:
    info = read_lerobot_info(dataset)
    raw = info.to_dict()
    raw["features"].clear()
    defaults = {"timestamp", "frame_index", "episode_index", "index", "task_index"}
    assert set(read_lerobot_info(dataset).features) == set(info.features) == {*FEATURES, *defaults}
    assert json.loads((dataset / "meta/info.json").read_text()) == info.to_dict()
    with pytest.raises(DatasetError, match=r"no feature 'observation\.wrist'.*observation\.state"):
        info.feature("observation.wrist")


def _with_info(tmp_path: Path, text: str) -> Path:
    (tmp_path / "meta").mkdir(parents=True)
    (tmp_path / "meta/info.json").write_text(text)
    return tmp_path


@pytest.mark.parametrize(("text", "match"), [
    (None, "is not a LeRobot dataset: .*info.json is missing"),
    ("{", "info.json is not valid JSON"),
    ("[1, 2]", "expected a JSON object"),
    ('{"fps": 30}', "no 'features' or 'fps' entry"),
    ('{"fps": 30, "features": {"x": {"dtype": "float32"}}}',
     "feature 'x' needs a 'dtype' and a 'shape'"),
    ('{"codebase_version": "v2.1", "fps": 30, "features": {}}',
     r"codebase_version v2\.1 is a LeRobot v2\.1 dataset.*reads v3\.0.*rrs convert-v21 .*--out"),
])  # fmt: skip
def test_what_is_not_a_v3_info_file_is_named(tmp_path: Path, text: str | None, match: str) -> None:
    root = tmp_path / "ds"
    if text is None:
        root.mkdir()
    else:
        _with_info(root, text)
    with pytest.raises(DatasetError, match=match):
        read_lerobot_info(root)
