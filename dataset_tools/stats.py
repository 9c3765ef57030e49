"""Statistics of features added to a LeRobot v3 dataset, in lerobot's own format.

lerobot's ``add_features`` copies the per-episode statistics of the source and writes no
statistics for what it adds. This module computes them with lerobot's functions
(``get_feature_stats``, ``aggregate_stats``: min, max, mean, std, count, q01..q99) and
writes them to both places lerobot keeps them:

- the ``stats/<feature>/<stat>`` columns of ``meta/episodes/*.parquet`` (what
  ``delete_episodes``, ``split_dataset`` and ``merge_datasets`` aggregate), and
- ``meta/stats.json`` (the dataset aggregate).

Image features get per-channel statistics of shape (3, 1, 1) scaled to [0, 1] from a
sample of frames, as lerobot computes them when it records a dataset.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs._optional import require
from rrs.errors import DatasetError

Stats = dict[str, NDArray[Any]]


def numeric_stats(values: NDArray[Any]) -> Stats:
    """Statistics of one episode's numeric feature, values (T,) or (T, D)."""
    cs = require("lerobot.datasets.compute_stats")
    arr = np.asarray(values)
    if arr.ndim not in (1, 2) or len(arr) == 0:
        raise DatasetError(f"numeric stats need (T,) or (T, D) values with T > 0, got {arr.shape}")
    out: Stats = cs.get_feature_stats(arr, axis=0, keepdims=arr.ndim == 1)
    return out


def image_stats(images: NDArray[np.uint8]) -> Stats:
    """Per-channel statistics (3, 1, 1) in [0, 1] of one episode's images (T, H, W, 3) uint8.

    Frames are sampled with lerobot's ``sample_indices`` (all of them up to 100 frames).
    """
    cs = require("lerobot.datasets.compute_stats")
    imgs = np.asarray(images)
    if imgs.ndim != 4 or imgs.shape[-1] != 3 or len(imgs) == 0:
        raise DatasetError(f"image stats need (T, H, W, 3) images, got {imgs.shape}")
    sampled = np.stack(
        [
            cs.auto_downsample_height_width(imgs[i].transpose(2, 0, 1))
            for i in cs.sample_indices(len(imgs))
        ]
    )
    raw = cs.get_feature_stats(sampled, axis=(0, 2, 3), keepdims=True)
    return {k: v if k == "count" else np.squeeze(v / 255.0, axis=0) for k, v in raw.items()}


def aggregate(per_episode: list[dict[str, Stats]]) -> dict[str, Stats]:
    """Dataset statistics from per-episode statistics (lerobot's ``aggregate_stats``)."""
    cs = require("lerobot.datasets.compute_stats")
    out: dict[str, Stats] = cs.aggregate_stats(per_episode)
    return out


def _column(values: list[NDArray[Any]]) -> Any:
    pa = require("pyarrow")
    return pa.array([np.asarray(v).tolist() for v in values])


def write_episode_stats(root: str | Path, per_episode: dict[int, dict[str, Stats]]) -> None:
    """Put ``stats/<feature>/<stat>`` columns into ``<root>/meta/episodes/*/*.parquet``.

    Args:
        root: Dataset root (the files are rewritten in place).
        per_episode: Episode index -> feature -> statistics; every episode of the dataset
            must be present, with the same features.

    Existing columns of the same name are replaced.
    """
    pq = require("pyarrow.parquet")
    files = sorted((Path(root) / "meta" / "episodes").glob("*/*.parquet"))
    if not files:
        raise DatasetError(f"{root}: no meta/episodes/*/*.parquet to add statistics to")
    for path in files:
        table = pq.read_table(path)
        episodes = table.column("episode_index").to_pylist()
        missing = [e for e in episodes if e not in per_episode]
        if missing:
            raise DatasetError(f"{path}: no statistics for episodes {missing}")
        first = per_episode[episodes[0]]
        for feature, stats in first.items():
            for stat in stats:
                name = f"stats/{feature}/{stat}"
                col = _column([per_episode[e][feature][stat] for e in episodes])
                if name in table.column_names:
                    table = table.set_column(table.column_names.index(name), name, col)
                else:
                    table = table.append_column(name, col)
        pq.write_table(table, path, compression="snappy")


def update_stats_json(
    root: str | Path, stats: dict[str, Stats], *, keep: set[str] | None = None
) -> None:
    """Add ``stats`` to ``<root>/meta/stats.json``.

    Args:
        root: Dataset root.
        stats: Feature -> aggregated statistics to add or replace.
        keep: Feature names whose existing entries survive (default: all).
    """
    utils = require("lerobot.datasets.utils")
    old = utils.load_stats(Path(root)) or {}
    merged = {k: v for k, v in old.items() if keep is None or k in keep}
    merged.update(stats)
    utils.write_stats(dict(sorted(merged.items())), Path(root))
