"""Ways a dataset goes bad on disk, each applied to a copy (the bad-input suite's inputs).

Every function takes a dataset root (a copy the test owns), damages it the way a careless
or unlucky user would, and returns the text the error message must contain (the file,
episode or frame it should name).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from dataset_tools.lerobot_info import read_lerobot_info

DATA = "data/chunk-000/file-000.parquet"
EPISODES = "meta/episodes/chunk-000/file-000.parquet"


def _edit_column(root: Path, key: str, edit: Callable[[np.ndarray], None]) -> None:
    path = root / DATA
    table = pq.read_table(path)
    col = table[key].combine_chunks()
    fixed = pa.types.is_fixed_size_list(col.type)
    values = np.asarray(col.flatten() if fixed else col).copy()
    matrix = values.reshape(len(table), -1)
    edit(matrix)
    arr = (
        pa.FixedSizeListArray.from_arrays(
            pa.array(matrix.reshape(-1), col.type.value_type), col.type.list_size
        )
        if fixed
        else pa.array(matrix.reshape(-1), col.type)
    )
    table = table.set_column(table.schema.get_field_index(key), table.schema.field(key), arr)
    pq.write_table(table, path)


def nan_action(root: Path) -> str:
    """A NaN in ``action`` at episode 0 frame 10."""
    _edit_column(root, "action", lambda m: m.__setitem__((10, 2), np.nan))
    return "episode 0 frame 10: action[2] is nan"


def inf_state(root: Path) -> str:
    """+inf in ``observation.state`` at episode 1's frame 3."""
    first = int(pq.read_table(root / EPISODES)["dataset_from_index"][1].as_py())
    _edit_column(root, "observation.state", lambda m: m.__setitem__((first + 3, 0), np.inf))
    return "episode 1 frame 3: observation.state[0] is inf"


def nan_label(root: Path) -> str:
    """A NaN in ``label.ee_pose`` (labelled datasets)."""
    _edit_column(root, "label.ee_pose", lambda m: m.__setitem__((5, 1), np.nan))
    return "episode 0 frame 5: label.ee_pose[1] is nan"


def swapped_timestamps(root: Path) -> str:
    """Two timestamps of episode 0 out of order (frames 20 and 21)."""

    def swap(m: np.ndarray) -> None:
        m[[20, 21]] = m[[21, 20]]

    _edit_column(root, "timestamp", swap)
    return "episode 0 frame 20: timestamp"


def wrong_fps(root: Path) -> str:
    """``info.json`` says 30 fps; the videos and timestamps run at 20."""
    path = root / "meta/info.json"
    info = read_lerobot_info(root).to_dict()
    info["fps"] = 30
    path.write_text(json.dumps(info, indent=4))
    return "1/fps"


def video_fps_mismatch(root: Path) -> str:
    """A camera's ``video.fps`` in ``info.json`` disagrees with the dataset fps."""
    path = root / "meta/info.json"
    info = read_lerobot_info(root).to_dict()
    key = next(k for k, f in info["features"].items() if f["dtype"] == "video")
    info["features"][key]["info"]["video.fps"] = 25
    path.write_text(json.dumps(info, indent=4))
    return f"{key} says video.fps 25"


def _video(root: Path) -> Path:
    return sorted((root / "videos").glob("*/chunk-000/file-000.mp4"))[0]


def truncated_video(root: Path) -> str:
    """The first camera's video cut to 40 % of its bytes (header intact)."""
    path = _video(root)
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * 0.4)])
    return str(path.relative_to(root))


def missing_video(root: Path) -> str:
    """The first camera's video deleted."""
    path = _video(root)
    path.unlink()
    return f"{path.relative_to(root)} is missing"


def missing_episode_rows(root: Path) -> str:
    """The last 30 data rows (of the last episode) deleted."""
    path = root / DATA
    table = pq.read_table(path)
    pq.write_table(table.slice(0, len(table) - 30), path)
    return "frames, the data files hold"


def truncated_parquet(root: Path) -> str:
    """The data file cut in half."""
    path = root / DATA
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return f"{DATA}: cannot read"


def missing_column(root: Path) -> str:
    """``observation.state`` dropped from the parquet only (``info.json`` still has it)."""
    path = root / DATA
    table = pq.read_table(path)
    pq.write_table(table.drop_columns(["observation.state"]), path)
    return "column 'observation.state' is missing"


def state_width(root: Path) -> str:
    """``info.json`` declares one more state component than the parquet holds."""
    path = root / "meta/info.json"
    info = read_lerobot_info(root).to_dict()
    ft = info["features"]["observation.state"]
    ft["shape"] = [ft["shape"][0] + 1]
    if isinstance(ft.get("names"), list):
        ft["names"] = [*ft["names"], "extra"]
    path.write_text(json.dumps(info, indent=4))
    return "observation.state has"


def missing_episodes_table(root: Path) -> str:
    """``meta/episodes/`` deleted."""
    import shutil

    shutil.rmtree(root / "meta/episodes")
    return "meta/episodes"


def malformed_info(root: Path) -> str:
    """``meta/info.json`` cut mid-way."""
    path = root / "meta/info.json"
    path.write_text(path.read_text()[:200])
    return "info.json is not valid JSON"


#: Every corruption that must make a loading command exit 2 with the named place.
CORRUPTIONS: dict[str, Callable[[Path], str]] = {
    f.__name__: f
    for f in (
        nan_action,
        inf_state,
        swapped_timestamps,
        wrong_fps,
        video_fps_mismatch,
        truncated_video,
        missing_video,
        missing_episode_rows,
        truncated_parquet,
        missing_column,
        state_width,
        missing_episodes_table,
        malformed_info,
    )
}


def nan_label_ee(root: Path) -> str:
    """A NaN in ``label.ee_pose`` at episode 0 frame 5 (labelled datasets)."""
    return nan_label(root)


def missing_label_column(root: Path) -> str:
    """``label.ee_pose`` dropped from the parquet only (labelled datasets)."""
    path = root / DATA
    table = pq.read_table(path)
    pq.write_table(table.drop_columns(["label.ee_pose"]), path)
    return "column 'label.ee_pose' is missing"


def malformed_subtasks(root: Path) -> str:
    """``meta/rain/subtasks.json`` cut mid-way."""
    path = root / "meta/rain/subtasks.json"
    path.write_text(path.read_text()[:50])
    return "subtasks.json"


#: Corruptions of a labelled dataset (for augment, train and validate).
LABELLED_CORRUPTIONS: dict[str, Callable[[Path], str]] = {
    f.__name__: f
    for f in (
        nan_label_ee,
        nan_action,
        swapped_timestamps,
        truncated_video,
        missing_label_column,
        state_width,
        missing_episode_rows,
    )
}


def tree_hash(root: Path) -> dict[str, str]:
    """Relative path -> SHA-256 of every file (and symlink target) under ``root``."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        if p.is_symlink():
            out[rel] = "link:" + str(p.readlink())
        elif p.is_file():
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def valid_on_empty_slot(root: Path) -> str:
    """``label.rrs.valid`` = 1 on the first empty slot (its fields hold the -1 sentinel)."""
    hit: list[int] = []

    def mark(m: np.ndarray) -> None:
        i, j = (int(v) for v in np.argwhere(m == 0)[0])
        m[i, j] = 1
        hit.extend([i, j])

    _edit_column(root, "label.rrs.valid", mark)
    return f"frame {hit[0]} slot {hit[1]}: valid, but its reference subtask -1"
