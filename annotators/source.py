"""The source dataset as the annotators read it: checked features, per-episode arrays.

Checks (each failure a :class:`DatasetError` naming the dataset, feature, episode, frame):
``observation.state`` and ``action`` exist, at least one camera exists, and state and
actions are finite. The files are read with pyarrow and PyAV
(:class:`~dataset_tools.local_dataset.LocalDataset`), not through lerobot's
``LeRobotDataset``, whose import (torch, torchvision) costs more CPU than tracking a small
dataset.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.integrity import check_dataset
from dataset_tools.local_dataset import LocalDataset
from rrs.core.errors import DatasetError


@dataclass(frozen=True)
class EpisodeSpan:
    """One episode: its index, task text and rows ``[start, stop)`` of the dataset."""

    index: int
    task: str
    start: int
    stop: int

    @property
    def length(self) -> int:
        """Number of frames."""
        return self.stop - self.start


def feature_names(info: dict[str, Any]) -> list[str] | None:
    """Component names of a vector feature (lists, or lerobot's older ``{"motors": [...]}``)."""
    names = info.get("names")
    if isinstance(names, dict):
        names = next(iter(names.values()), None)
    return [str(n) for n in names] if isinstance(names, list) else None


@dataclass(frozen=True)
class EpisodeColumns:
    """One episode's columns, standing in for :class:`SourceDataset` in a per-episode job.

    Attributes:
        root: Dataset root.
        fps: Frame rate, Hz.
        action_dim: Size of ``action``.
        features: lerobot feature entries.
        columns: ``observation.state``, ``action`` (and the simulator state where stored),
            this episode's rows only.
    """

    root: Path
    fps: float
    action_dim: int
    features: dict[str, Any]
    columns: dict[str, NDArray[Any]]

    def episode(self, span: EpisodeSpan, key: str) -> NDArray[Any]:
        """Column ``key`` of this episode (``span`` is the episode these columns are of)."""
        return self.columns[key]


class SourceDataset:
    """A LeRobot dataset opened for annotation.

    Args:
        root: Dataset root.
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        check_dataset(self.root)
        self.dataset = LocalDataset.open(self.root)
        feats = self.dataset.features
        for key in (schema.STATE, schema.ACTION):
            if key not in feats:
                raise DatasetError(
                    f"{self.root}: feature {key!r} is missing; annotation needs "
                    f"observation.state and action (features: {sorted(feats)})"
                )
        self.views = tuple(
            k[len(schema.IMAGE_PREFIX) :] for k in feats if k.startswith(schema.IMAGE_PREFIX)
        )
        if not self.views:
            raise DatasetError(f"{self.root}: no camera feature observation.images.<view>")
        self.features: dict[str, Any] = dict(feats)
        self.fps = float(self.dataset.fps)
        self.state_names = feature_names(feats[schema.STATE])
        self.action_names = feature_names(feats[schema.ACTION])
        self.robot_type: str | None = self.dataset.info.robot_type
        self.action_dim = int(feats[schema.ACTION]["shape"][0])
        self.episodes = self._spans()
        cols = [schema.STATE, schema.ACTION, "episode_index"]
        self.columns: dict[str, NDArray[Any]] = self.dataset.columns(cols)
        self._check_rows()

    def _spans(self) -> list[EpisodeSpan]:
        eps = self.dataset.episodes
        spans = []
        for row in eps:
            tasks = row["tasks"]
            spans.append(
                EpisodeSpan(
                    int(row["episode_index"]),
                    str(tasks[0]) if tasks else "",
                    int(row["dataset_from_index"]),
                    int(row["dataset_to_index"]),
                )
            )
        return sorted(spans, key=lambda s: s.start)

    def _check_rows(self) -> None:
        ep = self.columns["episode_index"].reshape(-1)
        for span in self.episodes:
            if np.any(ep[span.start : span.stop] != span.index):
                raise DatasetError(
                    f"{self.root}: rows {span.start}..{span.stop - 1} are not all "
                    f"episode {span.index} (meta/episodes disagrees with data)"
                )
            for key in (schema.STATE, schema.ACTION):
                bad = ~np.isfinite(self.columns[key][span.start : span.stop]).all(axis=1)
                if bad.any():
                    raise DatasetError(
                        f"{self.root}: episode {span.index} frame "
                        f"{int(np.flatnonzero(bad)[0])}: {key} has NaN or inf"
                    )

    def episode(self, span: EpisodeSpan, key: str) -> NDArray[Any]:
        """Rows of column ``key`` (state, action, episode index) for one episode."""
        return self.columns[key][span.start : span.stop]

    def episode_columns(self, span: EpisodeSpan) -> EpisodeColumns:
        """One episode's columns, detached from the dataset (what a worker needs)."""
        cols = {k: v[span.start : span.stop] for k, v in self.columns.items()}
        if schema.SIM_STATE in self.features:  # wide (hundreds of values): read per episode
            cols[schema.SIM_STATE] = self.dataset.episode_column(span.index, schema.SIM_STATE)
        return EpisodeColumns(self.root, self.fps, self.action_dim, self.features, cols)

    def has_segmentation(self, view: str) -> bool:
        """Whether the dataset carries ``label.segmentation.<view>``."""
        return f"{schema.SEGMENTATION_PREFIX}{view}" in self.features

    def image_size(self, view: str) -> tuple[int, int]:
        """(height, width) of a camera's images."""
        h, w = self.features[f"{schema.IMAGE_PREFIX}{view}"]["shape"][:2]
        return int(h), int(w)
