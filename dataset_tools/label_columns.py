"""Adding label columns to a LeRobot dataset, plus their statistics.

:func:`dataset_tools.parquet_labels.write_label_columns` writes the columns (added, or
replacing labels the dataset already has) into a copy of the dataset, one data file at a
time with pyarrow (what lerobot's ``add_features`` writes, without its per-value Python
copies); videos are copied file by file, never re-encoded. :mod:`dataset_tools.stats` writes
the statistics of what was added (per episode into ``meta/episodes``, aggregated into
``meta/stats.json``): lerobot's own statistics for numeric labels, per-id coverage statistics
for per-pixel maps (:func:`dataset_tools.stats.id_map_stats`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools import stats as dstats
from dataset_tools.parquet_labels import write_label_columns
from dataset_tools.schema import LabelFeature, flatten


def episode_stats(values: NDArray[Any], feature: LabelFeature) -> dstats.Stats:
    """One episode's statistics of ``feature`` (values (T, *shape))."""
    if feature.name.startswith(schema.OBJECT_MASKS_PREFIX):
        return dstats.id_map_stats(np.asarray(values), bitmask=True)
    if feature.name.startswith(schema.SEGMENTATION_PREFIX):
        return dstats.id_map_stats(np.asarray(values))
    return dstats.numeric_stats(flatten(values, feature))


def add_label_columns(
    src: Path,
    out: Path,
    *,
    features: tuple[LabelFeature, ...],
    labels: dict[str, NDArray[Any]],
    episodes: list[tuple[int, int, int]],
) -> None:
    """Write ``src`` plus ``labels`` as a new LeRobot dataset at ``out`` (must not exist).

    Args:
        src: The source dataset's root (only read).
        out: Destination root.
        features: The label features to add (or replace where the source has them).
        labels: Feature name -> values for every row of the source, logical shape (N, ...);
            id maps (N, H, W).
        episodes: ``(episode_index, first_row, stop_row)`` of every episode.
    """
    write_label_columns(
        Path(src),
        out,
        infos={f.name: f.lerobot_info() for f in features},
        columns={f.name: flatten(labels[f.name], f) for f in features},
    )
    per_episode = {
        e: {f.name: episode_stats(labels[f.name][a:b], f) for f in features} for e, a, b in episodes
    }
    dstats.write_episode_stats(out, per_episode)
    dstats.update_stats_json(out, dstats.aggregate(list(per_episode.values())))
