"""Writing labels onto a dataset: SRC + label features -> a new LeRobot dataset at DST.

The one writer behind ``rrs annotate`` (per-frame labels) and ``rrs augment``
(``label.rrs.*``).

lerobot's ``add_features`` does the copy: it rewrites the data parquet files with the
added columns (existing columns, segmentation PNGs included, keep their bytes), copies the
videos file by file (never re-encoded) and the episode metadata. It computes no statistics
for what it adds, so :mod:`dataset_tools.stats` writes them (per episode into
``meta/episodes``, aggregated into ``meta/stats.json``). ``meta/rain/`` of SRC (scene,
assets, cameras) is copied, its ``info.json``/``subtasks.json`` replaced, and an optional
callback adds further files (the candidate report of ``augment``). Labels SRC
already has (a re-annotation, or tracked masks replacing segmentation) are first removed
with ``remove_feature`` into a staging copy (``add_features`` refuses existing names).

Everything is written into a temporary sibling of DST that is renamed when complete; SRC
is only read.
"""

from __future__ import annotations

import io
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import stats as dstats
from dataset_tools.lerobot_io import atomic_output_dir, open_dataset, to_rgb_ids
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, write_rain_meta
from dataset_tools.schema import LabelFeature, flatten
from rrs._optional import require


def png_bytes(ids: NDArray[np.uint8]) -> bytes:
    """Lossless PNG of an (H, W) id map stored lerobot-style as 3 equal channels."""
    image = require("PIL.Image")
    buf = io.BytesIO()
    image.fromarray(to_rgb_ids(ids)).save(buf, format="PNG")
    return buf.getvalue()


def _column(values: NDArray[Any], feature: LabelFeature) -> NDArray[Any]:
    if feature.is_image:
        col = np.empty(len(values), dtype=object)
        col[:] = [{"bytes": png_bytes(v), "path": None} for v in values]
        return col
    flat = flatten(values, feature)
    if flat.ndim == 1:
        return flat
    col = np.empty(len(flat), dtype=object)
    col[:] = list(flat)
    return col


def _episode_stats(values: NDArray[Any], feature: LabelFeature) -> dstats.Stats:
    if feature.is_image:
        return dstats.image_stats(to_rgb_ids(values) if values.ndim == 3 else values)
    return dstats.numeric_stats(flatten(values, feature))


def write_with_labels(
    source: Any,
    out: Path,
    *,
    features: tuple[LabelFeature, ...],
    labels: dict[str, NDArray[Any]],
    episodes: list[tuple[int, int, int]],
    meta: RainMeta,
    extra: Callable[[Path], None] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write SRC plus ``labels`` to ``out``.

    Args:
        source: The source dataset: a root directory or an opened ``LeRobotDataset``.
        out: Destination directory.
        features: The label features to add (or replace when SRC already has them).
        labels: Feature name -> values for every row of SRC, logical shape (N, ...);
            id maps (N, H, W) uint8 for image features.
        episodes: ``(episode_index, first_row, stop_row)`` of every episode.
        meta: The ``meta/rain`` content of DST.
        extra: Writes further files into DST's ``meta/rain`` directory.
        overwrite: Replace an existing ``out``.

    Returns:
        The absolute path of DST.
    """
    tools = require("lerobot.datasets.dataset_tools")
    require("datasets").disable_progress_bars()
    lerobot = open_dataset(source) if isinstance(source, (str, Path)) else source
    src = Path(lerobot.root)
    with atomic_output_dir(out, overwrite=overwrite, create=False) as tmp:
        stage = tmp.with_name(tmp.name + "-stage")
        try:
            add = {f.name: (_column(labels[f.name], f), f.lerobot_info()) for f in features}
            replace = [f.name for f in features if f.name in lerobot.meta.features]
            base = lerobot
            if replace:  # modify_features refuses to add a feature it is asked to remove
                tools.remove_feature(lerobot, replace, output_dir=stage, repo_id=lerobot.repo_id)
                base = open_dataset(stage)
            tools.add_features(base, add, output_dir=tmp, repo_id=lerobot.repo_id)
        finally:
            shutil.rmtree(stage, ignore_errors=True)
        per_episode = {
            e: {f.name: _episode_stats(labels[f.name][a:b], f) for f in features}
            for e, a, b in episodes
        }
        dstats.write_episode_stats(tmp, per_episode)
        dstats.update_stats_json(tmp, dstats.aggregate(list(per_episode.values())))
        if (src / RAIN_DIR).is_dir():
            shutil.copytree(src / RAIN_DIR, tmp / RAIN_DIR, dirs_exist_ok=True)
        write_rain_meta(tmp, meta)
        if extra is not None:
            extra(tmp / RAIN_DIR)
        shutil.rmtree(tmp / "images", ignore_errors=True)
    return Path(out).absolute()
