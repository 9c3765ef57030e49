"""Adding label columns to a LeRobot dataset with lerobot's ``add_features``, plus their stats.

lerobot's ``add_features`` rewrites the data parquet files with the added columns (existing
columns keep their values), copies the videos file by file (never re-encoded) and the
episode metadata, and computes no statistics for what it adds; :mod:`dataset_tools.stats`
writes them (per episode into ``meta/episodes``, aggregated into ``meta/stats.json``):
lerobot's own statistics for numeric labels, per-id coverage statistics for per-pixel maps
(:func:`dataset_tools.stats.id_map_stats`). Labels the dataset already has are first removed
with ``remove_feature`` into a staging copy (``add_features`` refuses existing names).
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools import stats as dstats
from dataset_tools.schema import LabelFeature, flatten
from rrs._optional import require


def column(values: NDArray[Any], feature: LabelFeature) -> NDArray[Any]:
    """Values (N, *shape) -> what ``add_features`` stores: (N,) scalars or N flat vectors."""
    flat = flatten(values, feature)
    if flat.ndim == 1:
        return flat
    col = np.empty(len(flat), dtype=object)
    col[:] = list(flat)
    return col


def episode_stats(values: NDArray[Any], feature: LabelFeature) -> dstats.Stats:
    """One episode's statistics of ``feature`` (values (T, *shape))."""
    if feature.name.startswith(schema.OBJECT_MASKS_PREFIX):
        return dstats.id_map_stats(np.asarray(values), bitmask=True)
    if feature.name.startswith(schema.SEGMENTATION_PREFIX):
        return dstats.id_map_stats(np.asarray(values))
    return dstats.numeric_stats(flatten(values, feature))


def add_label_columns(
    dataset: Any,
    out: Path,
    *,
    features: tuple[LabelFeature, ...],
    labels: dict[str, NDArray[Any]],
    episodes: list[tuple[int, int, int]],
) -> None:
    """Write ``dataset`` plus ``labels`` as a new LeRobot dataset at ``out`` (must not exist).

    Args:
        dataset: The source, an opened ``LeRobotDataset``.
        out: Destination root.
        features: The label features to add (or replace where the source has them).
        labels: Feature name -> values for every row of the source, logical shape (N, ...);
            id maps (N, H, W).
        episodes: ``(episode_index, first_row, stop_row)`` of every episode.
    """
    tools = require("lerobot.datasets.dataset_tools")
    require("datasets").disable_progress_bars()
    stage = out.with_name(out.name + "-stage")
    try:
        add = {f.name: (column(labels[f.name], f), f.lerobot_info()) for f in features}
        replace = [f.name for f in features if f.name in dataset.meta.features]
        base = dataset
        if replace:  # modify_features refuses to add a feature it is asked to remove
            tools.remove_feature(dataset, replace, output_dir=stage, repo_id=dataset.repo_id)
            lerobot_dataset = require("lerobot.datasets.lerobot_dataset")
            base = lerobot_dataset.LeRobotDataset(
                repo_id=dataset.repo_id, root=stage, video_backend=dataset.video_backend
            )
        tools.add_features(base, add, output_dir=out, repo_id=dataset.repo_id)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    per_episode = {
        e: {f.name: episode_stats(labels[f.name][a:b], f) for f in features} for e, a, b in episodes
    }
    dstats.write_episode_stats(out, per_episode)
    dstats.update_stats_json(out, dstats.aggregate(list(per_episode.values())))
