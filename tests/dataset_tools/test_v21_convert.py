"""A LeRobot v2.1 dataset, written here in v2.1's layout, becomes a v3.0 dataset that lerobot
loads with the same frames; the source is not changed, and v2.1 is named where it is refused."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from mcap_cases import tree_digest
from PIL import Image

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.v21_convert import convert_v21
from rrs.cli import main
from rrs.core.errors import DatasetError

FPS, LENGTHS, CAM = 10, (6, 4), "observation.images.front"


def _stats(values: np.ndarray) -> dict[str, list[float]]:
    v = values.reshape(len(values), -1).astype(np.float64)
    return {"min": v.min(0).tolist(), "max": v.max(0).tolist(), "mean": v.mean(0).tolist(),
            "std": v.std(0).tolist(), "count": [len(v)]}  # fmt: skip


def write_v21(root: Path) -> dict[int, np.ndarray]:
    """Two episodes in LeRobot v2.1's layout: one parquet and one AV1 video per episode,
    ``meta/*.jsonl``; returns each episode's state."""
    from lerobot.datasets.video_utils import encode_video_frames

    feats = {
        "observation.state": {"dtype": "float32", "shape": [2], "names": ["a", "b"]},
        "action": {"dtype": "float32", "shape": [2], "names": ["a", "b"]},
        CAM: {"dtype": "video", "shape": [64, 64, 3], "names": ["height", "width", "channels"],
              "info": {"video.fps": float(FPS), "video.codec": "av1",
                       "video.pix_fmt": "yuv420p", "video.is_depth_map": False,
                       "has_audio": False}},
        **{k: {"dtype": d, "shape": [1], "names": None} for k, d in (
            ("timestamp", "float32"), ("frame_index", "int64"), ("episode_index", "int64"),
            ("index", "int64"), ("task_index", "int64"))},
    }  # fmt: skip
    (root / "meta").mkdir(parents=True)
    states, index, episodes, stats = {}, 0, [], []
    for e, n in enumerate(LENGTHS):
        state = np.stack([np.arange(n), np.full(n, e)], 1).astype(np.float32) + 0.5
        states[e] = state
        table = pa.table({
            "observation.state": pa.array(state.tolist(), pa.list_(pa.float32(), 2)),
            "action": pa.array((state * 2).tolist(), pa.list_(pa.float32(), 2)),
            "timestamp": pa.array(np.arange(n, dtype=np.float32) / FPS),
            "frame_index": pa.array(np.arange(n)), "episode_index": pa.array(np.full(n, e)),
            "index": pa.array(np.arange(index, index + n)),
            "task_index": pa.array(np.zeros(n, int)),
        })  # fmt: skip
        path = root / f"data/chunk-000/episode_{e:06d}.parquet"
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(table, path)
        frames = root / f"frames_{e}"
        frames.mkdir()
        for t in range(n):
            grey = Image.fromarray(np.full((64, 64, 3), 40 * t, np.uint8))
            grey.save(frames / f"frame-{t:06d}.png")
        video = root / f"videos/chunk-000/{CAM}/episode_{e:06d}.mp4"
        video.parent.mkdir(parents=True, exist_ok=True)
        encode_video_frames(frames, video, FPS)
        for f in frames.iterdir():
            f.unlink()
        frames.rmdir()
        episodes.append({"episode_index": e, "tasks": ["pick the cube"], "length": n})
        ts = np.arange(n, dtype=np.float32) / FPS
        stats.append({"episode_index": e, "stats": {
            "observation.state": _stats(state), "action": _stats(state * 2),
            "timestamp": _stats(ts), "frame_index": _stats(np.arange(n)),
            "episode_index": _stats(np.full(n, e)), "index": _stats(np.arange(index, index + n)),
            "task_index": _stats(np.zeros(n)),
            CAM: {k: np.full((3, 1, 1), 0.5).tolist() for k in ("min", "max", "mean", "std")}
            | {"count": [n]}}})  # fmt: skip
        index += n
    (root / "meta/info.json").write_text(json.dumps({
        "codebase_version": "v2.1", "robot_type": "so101_follower", "total_episodes": 2,
        "total_frames": sum(LENGTHS), "total_tasks": 1, "total_videos": 2, "total_chunks": 1,
        "chunks_size": 1000, "fps": FPS, "splits": {"train": "0:2"},
        "data_path": "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet",
        "video_path": "videos/chunk-{episode_chunk:03d}/{video_key}/"
                      "episode_{episode_index:06d}.mp4",
        "features": feats}, indent=4))  # fmt: skip
    for name, rows in (("tasks", [{"task_index": 0, "task": "pick the cube"}]),
                       ("episodes", episodes), ("episodes_stats", stats)):
        (root / f"meta/{name}.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return states


@pytest.fixture(scope="module")
def v21(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[int, np.ndarray]]:
    root = tmp_path_factory.mktemp("v21") / "so101_pick"
    return root, write_v21(root)


def test_a_v21_dataset_is_named_and_the_conversion_is_offered(
    v21: tuple[Path, dict[int, np.ndarray]], capsys: pytest.CaptureFixture[str]
) -> None:
    root, _ = v21
    with pytest.raises(DatasetError, match=r"codebase_version v2\.1 .*rrs convert-v21 "):
        read_lerobot_info(root)
    assert main(["info", str(root)]) == 2
    assert "rrs convert-v21" in capsys.readouterr().err


def test_conversion_writes_a_v30_copy_with_the_same_frames(
    v21: tuple[Path, dict[int, np.ndarray]], tmp_path: Path
) -> None:
    root, states = v21
    before = tree_digest(root)
    out = tmp_path / "so101_pick_v30"
    summary = convert_v21(root, out)
    assert tree_digest(root) == before  # the source is not changed
    assert (summary.episodes, summary.frames, summary.videos) == (2, sum(LENGTHS), [CAM])
    info = read_lerobot_info(out)
    assert info.codebase_version == "v3.0" and info.fps == FPS
    ds = open_dataset(out)
    assert ds.num_episodes == 2 and ds.num_frames == sum(LENGTHS)
    got = np.stack([ds[i]["observation.state"].numpy() for i in range(ds.num_frames)])
    np.testing.assert_array_equal(got, np.concatenate([states[0], states[1]]))
    frame = ds[LENGTHS[0] + 2][CAM].numpy()  # episode 1, frame 2: grey level 80 / 255
    assert frame.shape == (3, 64, 64) and abs(float(frame.mean()) - 80 / 255) < 0.03
    assert main(["convert-v21", str(root), "--out", str(out)]) == 2  # exists: no --overwrite


def test_only_a_v21_dataset_is_converted(tmp_path: Path) -> None:
    (tmp_path / "v3/meta").mkdir(parents=True)
    (tmp_path / "v3/meta/info.json").write_text('{"codebase_version": "v3.0"}')
    with pytest.raises(DatasetError, match="already v3"):
        convert_v21(tmp_path / "v3", tmp_path / "out")
    assert not (tmp_path / "out").exists()
