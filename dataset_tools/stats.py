"""Statistics of features added to a LeRobot v3 dataset, in lerobot's own format.

lerobot's ``add_features`` copies the per-episode statistics of the source and writes no
statistics for what it adds. This module computes them in lerobot's layout and by its
rules (``get_feature_stats``, ``aggregate_stats``: min, max, mean, std, count, q01..q99;
NumPy only, since lerobot's module imports torch) and writes them to both places lerobot
keeps them:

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

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from rrs.core._optional import require
from rrs.core.errors import DatasetError

Stats = dict[str, NDArray[Any]]


#: The quantiles lerobot keeps (``DEFAULT_QUANTILES``), as keys ``q01`` .. ``q99``.
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)


def _quantile_key(q: float) -> str:
    return f"q{int(q * 100):02d}"


def numeric_stats(values: NDArray[Any]) -> Stats:
    """Statistics of one episode's numeric feature, values (T,) or (T, D).

    lerobot's keys and shapes (``get_feature_stats(values, axis=0, keepdims=values.ndim ==
    1)``): ``min``, ``max``, ``mean``, ``std`` (population) and ``q01`` .. ``q99``, each (D,)
    (or (1,) for (T,) values), and ``count`` (1,) = T. The quantiles are exact (linear
    interpolation) where lerobot's recorder estimates them from a 5,000-bin histogram; a
    single frame gets its mean as every quantile, as lerobot does. Computed with NumPy
    only: lerobot's module imports torch (about 4 s a command).
    """
    arr = np.asarray(values)
    if arr.ndim not in (1, 2) or len(arr) == 0:
        raise DatasetError(f"numeric stats need (T,) or (T, D) values with T > 0, got {arr.shape}")
    x = arr.reshape(len(arr), -1).astype(np.float64)
    out: Stats = {"min": x.min(axis=0), "max": x.max(axis=0), "mean": x.mean(axis=0),
                  "std": x.std(axis=0), "count": np.array([len(x)])}  # fmt: skip
    for q in QUANTILES:
        out[_quantile_key(q)] = np.quantile(x, q, axis=0) if len(x) > 1 else out["mean"].copy()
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
    cov = coverage(maps, bitmask=bitmask)
    out: Stats = {
        "min": cov.min(axis=0),
        "max": cov.max(axis=0),
        "mean": cov.mean(axis=0),
        "std": cov.std(axis=0),
        "count": np.array([len(cov)]),
    }
    for q in QUANTILES:
        out[_quantile_key(q)] = np.quantile(cov, q, axis=0)
    return out


def _aggregate_feature(parts: list[Stats]) -> Stats:
    count = np.stack([np.asarray(p["count"]) for p in parts])  # (E, 1)
    counts = count.astype(np.float64)
    total = counts.sum(axis=0)
    means = np.stack([p["mean"] for p in parts])
    w = counts.reshape(counts.shape + (1,) * (means.ndim - counts.ndim))
    mean = (means * w).sum(axis=0) / total
    var = ((np.stack([p["std"] for p in parts]) ** 2 + (means - mean) ** 2) * w).sum(axis=0)
    out: Stats = {"min": np.min(np.stack([p["min"] for p in parts]), axis=0),
                  "max": np.max(np.stack([p["max"] for p in parts]), axis=0),
                  "mean": mean, "std": np.sqrt(var / total),
                  "count": count.sum(axis=0)}  # fmt: skip
    for key in (k for k in parts[0] if k[:1] == "q" and k[1:].isdigit()):
        if all(key in p for p in parts):
            out[key] = (np.stack([p[key] for p in parts]) * w).sum(axis=0) / total
    return out


def aggregate(per_episode: list[dict[str, Stats]]) -> dict[str, Stats]:
    """Dataset statistics from per-episode statistics, by lerobot's ``aggregate_stats`` rule.

    Per feature: min of the minima, max of the maxima, the count-weighted mean, the pooled
    (parallel-algorithm) standard deviation, count-weighted quantiles and the summed count;
    a feature missing from some episodes is aggregated over those that have it.
    """
    keys = sorted({k for stats in per_episode for k in stats})
    return {k: _aggregate_feature([s[k] for s in per_episode if k in s]) for k in keys}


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
    path = Path(root) / "meta" / "stats.json"
    old = json.loads(path.read_text()) if path.is_file() else {}
    merged: dict[str, Any] = {k: v for k, v in old.items() if keep is None or k in keep}
    merged.update({k: {n: np.asarray(v).tolist() for n, v in st.items()}
                   for k, st in stats.items()})  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)  # lerobot's write_stats layout: 4-space JSON
    path.write_text(json.dumps(dict(sorted(merged.items())), indent=4, ensure_ascii=False))
