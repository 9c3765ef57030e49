"""Adding label columns to a LeRobot dataset, plus their statistics.

:func:`dataset_tools.parquet_labels.write_label_columns` writes the columns (added, or
replacing labels the dataset already has) into a copy of the dataset, one data file at a
time with pyarrow (what lerobot's ``add_features`` writes, without its per-value Python
copies); videos are copied file by file, never re-encoded. :mod:`dataset_tools.stats` writes
the statistics of what was added (per episode into ``meta/episodes``, aggregated into
``meta/stats.json``): lerobot's own statistics for numeric labels, per-id coverage statistics
for per-pixel maps (:func:`dataset_tools.stats.id_map_stats`).

:class:`LabelStream` takes the labels one episode at a time (columns streamed to disk, only
each episode's statistics kept), so memory does not grow with the dataset;
:func:`add_label_columns` is the same for labels held in full.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools import stats as dstats
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.parquet_labels import GROUP_BYTES, LabelColumnWriter
from dataset_tools.schema import LabelFeature, flatten
from rrs.core.errors import DatasetError


def episode_stats(values: NDArray[Any], feature: LabelFeature) -> dstats.Stats:
    """One episode's statistics of ``feature`` (values (T, *shape))."""
    if feature.name.startswith(schema.OBJECT_MASKS_PREFIX):
        return dstats.id_map_stats(np.asarray(values), bitmask=True)
    if feature.name.startswith(schema.SEGMENTATION_PREFIX):
        return dstats.id_map_stats(np.asarray(values))
    return dstats.numeric_stats(flatten(values, feature))


class LabelStream:
    """``src`` plus label features, written to ``out`` (must not exist) episode by episode.

    Args:
        src: The source dataset's root (only read).
        out: Destination root.
        features: The label features to add (or replace where the source has them).
        group_bytes: See :class:`dataset_tools.parquet_labels.LabelColumnWriter`.

    Example::

        stream = LabelStream(src, out, features=feats)
        for episode, labels in results:   # data order
            stream.add_episode(episode, labels)
        stream.close()
    """

    def __init__(self, src: Path, out: Path, *, features: tuple[LabelFeature, ...],
                 group_bytes: int = GROUP_BYTES) -> None:  # fmt: skip
        self.features = features
        self.root = Path(out)
        infos = {f.name: f.lerobot_info() for f in features}
        self._columns = LabelColumnWriter(Path(src), self.root, infos=infos,
                                          group_bytes=group_bytes)  # fmt: skip
        self._stats: dict[int, dict[str, dstats.Stats]] = {}

    def add_episode(self, episode: int, labels: dict[str, NDArray[Any]], *,
                    stats: dict[str, dstats.Stats] | None = None) -> None:  # fmt: skip
        """The next episode's labels: feature name -> values (T, *logical shape).

        ``stats``: their :func:`episode_stats`, if the caller has computed them already.
        """
        self._stats[episode] = stats if stats is not None else {
            f.name: episode_stats(labels[f.name], f) for f in self.features}  # fmt: skip
        self._columns.append({f.name: flatten(labels[f.name], f) for f in self.features})

    def close(self) -> None:
        """Finish the data files and write the statistics."""
        self._columns.close()
        dstats.write_episode_stats(self.root, self._stats)
        dstats.update_stats_json(self.root, dstats.aggregate(list(self._stats.values())))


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
        episodes: ``(episode_index, first_row, stop_row)`` of every episode, in data order.
    """
    total = read_lerobot_info(src).total_frames
    for f in features:
        if len(labels[f.name]) != total:
            n = len(labels[f.name])
            raise DatasetError(f"{src}: {f.name} has {n} rows, the dataset {total}")
    stream = LabelStream(Path(src), out, features=features)
    for e, a, b in episodes:
        stream.add_episode(e, {f.name: labels[f.name][a:b] for f in features})
    stream.close()
