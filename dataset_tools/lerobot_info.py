"""``meta/info.json`` of a LeRobot v3 dataset, read and checked in one place.

:func:`read_lerobot_info` is the only reader of the file: every consumer (readers, writers,
checkers, the CLI) takes the typed :class:`LeRobotInfo` it returns. A file that is missing,
not JSON, not a mapping with ``features`` and ``fps``, or written by LeRobot v2.x is a
:class:`~rrs.core.errors.DatasetError` naming the file and what to do.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rrs.core.errors import DatasetError

__all__ = ["Feature", "LeRobotInfo", "codebase_version", "info_path", "read_lerobot_info"]

#: Feature dtypes stored as media files or encoded images, not as numeric columns.
MEDIA_DTYPES = ("image", "video")


@dataclass(frozen=True)
class Feature:
    """One entry of ``features``.

    Attributes:
        key: Feature name (``observation.state``, ``observation.images.front``, ...).
        dtype: lerobot dtype (``float32``, ``int64``, ``video``, ``image``, ...).
        shape: Shape of one frame's value (``(H, W, C)`` for images and videos).
        names: Component names (lerobot's older ``{"motors": [...]}`` flattened), or ``()``.
        info: The entry's ``info`` mapping (video codec, fps, ...), or empty.
    """

    key: str
    dtype: str
    shape: tuple[int, ...]
    names: tuple[str, ...] = ()
    info: Mapping[str, Any] = field(default_factory=dict)

    @property
    def is_media(self) -> bool:
        """Stored as video or image, not as a numeric column."""
        return self.dtype in MEDIA_DTYPES

    @property
    def size(self) -> int:
        """Values per frame (the product of ``shape``)."""
        return math.prod(self.shape)


@dataclass(frozen=True)
class LeRobotInfo:
    """The typed contents of ``meta/info.json``.

    Attributes:
        path: The file.
        codebase_version: lerobot's format version (``v3.0``).
        fps: Frames per second of every episode.
        total_frames / total_episodes / total_tasks: The dataset's totals.
        robot_type: The recording robot (``None`` if not given).
        data_path / video_path: Format strings of the data and video files.
        features: Every feature by name, in the file's order.
        raw: The file as read (a private copy), for the writers that rewrite it.
    """

    path: Path
    codebase_version: str
    fps: float
    total_frames: int
    total_episodes: int
    total_tasks: int
    robot_type: str | None
    data_path: str
    video_path: str | None
    features: Mapping[str, Feature]
    raw: Mapping[str, Any] = field(repr=False, default_factory=dict)

    @property
    def video_keys(self) -> list[str]:
        """The features stored as videos, in the file's order."""
        return [k for k, f in self.features.items() if f.dtype == "video"]

    def feature(self, key: str) -> Feature:
        """The feature ``key``, or a :class:`DatasetError` listing the dataset's features."""
        if key not in self.features:
            raise DatasetError(f"{self.path}: no feature {key!r}; it has {sorted(self.features)}")
        return self.features[key]

    def video_file(self, key: str, chunk_index: int, file_index: int) -> str:
        """The path, relative to the root, of one video file of ``key``."""
        if self.video_path is None:
            raise DatasetError(f"{self.path}: no 'video_path', but feature {key!r} is a video")
        return self.video_path.format(video_key=key, chunk_index=chunk_index,
                                      file_index=file_index)  # fmt: skip

    def data_file(self, chunk_index: int, file_index: int) -> str:
        """The path, relative to the root, of one data parquet file."""
        return self.data_path.format(chunk_index=chunk_index, file_index=file_index)

    def to_dict(self) -> dict[str, Any]:
        """A fresh, JSON-ready copy of the file's contents (for writers)."""
        return copy.deepcopy(dict(self.raw))


def info_path(root: str | Path) -> Path:
    """Where a dataset keeps ``info.json``."""
    return Path(root) / "meta" / "info.json"


def _names(entry: Any) -> tuple[str, ...]:
    names = entry.get("names")
    if isinstance(names, dict):  # lerobot's older {"motors": [...]}
        names = next(iter(names.values()), None)
    return tuple(str(n) for n in names) if isinstance(names, list) else ()


def _feature(path: Path, key: str, entry: Any) -> Feature:
    if not isinstance(entry, dict) or "dtype" not in entry or "shape" not in entry:
        raise DatasetError(f"{path}: feature {key!r} needs a 'dtype' and a 'shape'")
    return Feature(key=key, dtype=str(entry["dtype"]), shape=tuple(int(d) for d in entry["shape"]),
                   names=_names(entry), info=dict(entry.get("info") or {}))  # fmt: skip


def _read_raw(root: str | Path) -> tuple[Path, dict[str, Any]]:
    path = info_path(root)
    if not path.is_file():
        raise DatasetError(f"{root} is not a LeRobot dataset: {path} is missing")
    try:
        raw = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path} is not valid JSON: {exc}") from exc
    if not isinstance(raw, dict):
        raise DatasetError(f"{path}: expected a JSON object")
    return path, raw


def codebase_version(root: str | Path) -> str:
    """The ``codebase_version`` a dataset of any LeRobot version records (``""`` if none)."""
    return str(_read_raw(root)[1].get("codebase_version", ""))


def read_lerobot_info(root: str | Path) -> LeRobotInfo:
    """Read and check ``meta/info.json`` of the dataset at ``root``.

    Raises:
        DatasetError: Missing or unreadable file, no ``features``/``fps``, a malformed
            feature, or a LeRobot v2.x dataset (the message says how to convert it).
    """
    path, raw = _read_raw(root)
    version = str(raw.get("codebase_version", ""))
    if version.startswith(("v1", "v2")):
        raise DatasetError(
            f"{path}: codebase_version {version} is a LeRobot {version} dataset; this toolkit "
            f"reads v3.0. Convert it into a new folder with `rrs convert-v21 {root} --out "
            "DIR` (lerobot's own converter, offline; the source is not changed) and pass DIR"
        )
    if not isinstance(raw.get("features"), dict) or "fps" not in raw:
        raise DatasetError(f"{path}: no 'features' or 'fps' entry; not a LeRobot v3 dataset")
    features = {str(k): _feature(path, str(k), v) for k, v in raw["features"].items()}
    return LeRobotInfo(
        path=path, codebase_version=version, fps=float(raw["fps"]),
        total_frames=int(raw.get("total_frames", 0)),
        total_episodes=int(raw.get("total_episodes", 0)),
        total_tasks=int(raw.get("total_tasks", 0)), robot_type=raw.get("robot_type"),
        data_path=str(raw.get("data_path", "")), video_path=raw.get("video_path"),
        features=features, raw=copy.deepcopy(raw),
    )  # fmt: skip


def write_lerobot_info(root: str | Path, info: Mapping[str, Any]) -> Path:
    """Write ``meta/info.json`` as lerobot does (``write_info``: 4-space indent, UTF-8 kept).

    Args:
        root: A dataset root this command is creating (never a user's input).
        info: The whole file's contents (e.g. :meth:`LeRobotInfo.to_dict`, edited).
    """
    path = info_path(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(dict(info), indent=4, ensure_ascii=False), encoding="utf-8")
    return path
