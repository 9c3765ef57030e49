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

Per-pixel id maps are categorical, so per-pixel statistics of the stored bytes would mean
nothing (and lerobot's would be H*W long). :func:`id_map_stats` instead treats each frame as
the vector of **coverage fractions per id** (``label.segmentation.*``: 256 ids, the fraction
of the frame's pixels holding id i; ``label.object_masks.*``: 16 objects, the fraction with
bit id-1 set) and gives min, max, mean, std, count and the quantile keys over frames, the
keys lerobot aggregates, so ``merge_datasets`` and ``delete_episodes`` keep working: mean
coverage is exact under lerobot's count-weighted aggregation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from rrs.core._optional import require
from rrs.core.errors import DatasetError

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


def coverage(maps: NDArray[Any], *, bitmask: bool = False) -> NDArray[np.float64]:
    """(T, I) fraction of each frame's pixels per id (or per mask bit).

    Args:
        maps: (T, H, W) uint8 instance ids, or uint16 object bit masks with ``bitmask``.
        bitmask: Count bit b (object id b+1) instead of the id value.
    """
    arr = np.asarray(maps)
    if arr.ndim != 3 or len(arr) == 0 or arr.dtype.kind != "u":
        raise DatasetError(
            f"id-map stats need (T, H, W) unsigned maps, got {arr.dtype} {arr.shape}"
        )
    flat = arr.reshape(len(arr), -1)
    if bitmask:
        cols = [((flat >> b) & 1).mean(axis=1) for b in range(schema.OBJECT_MASK_BITS)]
        return np.stack(cols, axis=1).astype(np.float64)
    if arr.dtype != np.uint8:
        raise DatasetError(f"segmentation stats need uint8 ids, got {arr.dtype}")
    offset = np.arange(len(flat))[:, None] * schema.SEGMENTATION_IDS
    counts = np.bincount((flat + offset).ravel(), minlength=len(flat) * schema.SEGMENTATION_IDS)
    return counts.reshape(len(flat), schema.SEGMENTATION_IDS) / flat.shape[1]


def id_map_stats(maps: NDArray[Any], *, bitmask: bool = False) -> Stats:
    """Per-id coverage statistics of one episode's maps, in lerobot's stats layout.

    Args:
        maps: (T, H, W) uint8 ids, or uint16 bit masks with ``bitmask``.
        bitmask: Object bit masks (16 entries) instead of instance ids (256 entries).

    Returns:
        ``min``, ``max``, ``mean``, ``std`` and lerobot's quantile keys (``q01`` ..), each
        (I,) float64 coverage fractions in [0, 1]; ``count`` (1,) frames.
    """
    cs = require("lerobot.datasets.compute_stats")
    cov = coverage(maps, bitmask=bitmask)
    out: Stats = {
        "min": cov.min(axis=0),
        "max": cov.max(axis=0),
        "mean": cov.mean(axis=0),
        "std": cov.std(axis=0),
        "count": np.array([len(cov)]),
    }
    for q in cs.DEFAULT_QUANTILES:
        out[f"q{int(q * 100):02d}"] = np.quantile(cov, q, axis=0)
    return out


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
