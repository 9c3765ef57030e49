"""A LeRobot v3 dataset on disk, read with pyarrow: its info, episode table and columns.

What the annotators need to read a dataset (the features, the frame rate, each episode's
rows and video segment, the state and action columns), without lerobot's
``LeRobotDataset``: importing ``lerobot.datasets.lerobot_dataset`` pulls in torch and
torchvision, 4-5 s of CPU before a frame is read. The files are the ones lerobot reads
(``meta/info.json``, ``meta/episodes/*/*.parquet``, ``data/*/*.parquet``), checked first
by :func:`dataset_tools.integrity.check_dataset`; ``rrs validate`` still opens every
dataset with lerobot itself (``schema.lerobot``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from numpy.typing import NDArray

from dataset_tools.columns import read_columns, read_rows
from dataset_tools.integrity import check_files, read_episode_table
from dataset_tools.lerobot_info import LeRobotInfo, read_lerobot_info
from rrs.core.errors import DatasetError


@dataclass(frozen=True)
class LocalDataset:
    """A dataset's metadata, read once; columns and video paths on demand.

    Attributes:
        root: Dataset root.
        info: ``meta/info.json``.
        episodes: Rows of ``meta/episodes`` (statistics left out), by episode index.
    """

    root: Path
    info: LeRobotInfo
    episodes: tuple[dict[str, Any], ...]

    @classmethod
    def open(cls, root: str | Path, *, check: bool = False) -> LocalDataset:
        """Read the info and the episode table of the dataset at ``root``.

        Args:
            root: Dataset root.
            check: First check that every file the episode table refers to exists
                (:func:`dataset_tools.integrity.check_files`), as lerobot's loader needs.

        Raises:
            DatasetError: ``root`` is not a LeRobot dataset, or (``check``) a file is missing.
        """
        root = Path(root)
        if check:
            check_files(root)
        return cls(root, read_lerobot_info(root), tuple(read_episode_table(root)))

    @property
    def total_episodes(self) -> int:
        """Number of episodes in the episode table."""
        return len(self.episodes)

    @property
    def video_keys(self) -> list[str]:
        """Camera features stored as videos, in ``info.json`` order."""
        return [k for k, v in self.info.raw["features"].items() if v["dtype"] == "video"]

    @property
    def camera_keys(self) -> list[str]:
        """Camera features stored as videos or as images (lerobot's ``camera_keys``)."""
        return [k for k, v in self.info.raw["features"].items()
                if v["dtype"] in ("video", "image")]  # fmt: skip

    @property
    def fps(self) -> float:
        """Frames per second."""
        return self.info.fps

    @property
    def features(self) -> dict[str, Any]:
        """``info.json``'s features as lerobot's ``meta.features`` gives them (shapes as
        tuples)."""
        raw = self.info.raw["features"]
        return {k: {**v, "shape": tuple(v["shape"])} for k, v in raw.items()}

    def episode(self, index: int) -> dict[str, Any]:
        """The episode table's row of episode ``index``."""
        for row in self.episodes:
            if int(row["episode_index"]) == index:
                return row
        known = [int(r["episode_index"]) for r in self.episodes]
        raise DatasetError(f"{self.root}: no episode {index}; it has {known[:10]}...")

    def video_path(self, index: int, key: str) -> Path:
        """The video file holding camera feature ``key`` of episode ``index``."""
        row = self.episode(index)
        try:
            rel = self.info.video_file(key, int(row[f"videos/{key}/chunk_index"]),
                                       int(row[f"videos/{key}/file_index"]))  # fmt: skip
        except KeyError as exc:
            raise DatasetError(f"{self.root}/meta/episodes: episode {index} has no {exc}") from exc
        return self.root / rel

    def columns(self, keys: list[str]) -> dict[str, NDArray[Any]]:
        """Numeric columns over every frame, in row order: (rows, D) or (rows,)."""
        return read_columns(self.root, keys, [])

    def episode_column(self, index: int, key: str) -> NDArray[Any]:
        """One numeric column of episode ``index``: the rows of its data file only."""
        return self.episode_columns(index, [key])[key]

    def episode_columns(self, index: int, keys: list[str]) -> dict[str, NDArray[Any]]:
        """Numeric columns of episode ``index`` ((T, D) or (T,)), read from its data file in
        one pass."""
        row = self.episode(index)
        chunk, file = int(row["data/chunk_index"]), int(row["data/file_index"])
        same_file = [r for r in self.episodes
                     if (int(r["data/chunk_index"]), int(r["data/file_index"])) == (chunk, file)]
        first = min(int(r["dataset_from_index"]) for r in same_file)
        path = self.root / self.info.data_file(chunk, file)
        start, stop = int(row["dataset_from_index"]) - first, int(row["dataset_to_index"]) - first
        return read_rows(path, keys, start, stop)
