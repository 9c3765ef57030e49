"""Writing the augmented dataset: SRC + ``label.rrs.*`` -> a new LeRobot dataset at DST.

lerobot's ``modify_features`` copies SRC (data parquet rewritten with the added columns,
videos copied file by file, never re-encoded; ``label.rrs.*`` already in SRC are
replaced); :mod:`dataset_tools.stats` writes the statistics of every added feature (per
episode into ``meta/episodes``, aggregated into ``meta/stats.json``); ``meta/rain/`` of
SRC is copied, its ``info.json`` replaced and the candidate report added. Everything goes
into a temporary sibling of DST, renamed into place only when complete; on any error or
interruption the temporary directory is removed and DST is untouched.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import stats as dstats
from dataset_tools.lerobot_io import check_output_path, open_dataset, replace_dir
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, write_rain_meta
from dataset_tools.schema import LabelFeature, flatten
from rrs._optional import require


def _column(values: NDArray[Any], feature: LabelFeature) -> NDArray[Any]:
    flat = flatten(values, feature)
    if flat.ndim == 1:
        return flat
    col = np.empty(len(flat), dtype=object)
    col[:] = list(flat)
    return col


def write_augmented(
    src: Path,
    out: Path,
    *,
    features: tuple[LabelFeature, ...],
    labels: dict[str, NDArray[Any]],
    episodes: list[tuple[int, int, int]],
    meta: RainMeta,
    extra: Callable[[Path], None],
    overwrite: bool = False,
) -> Path:
    """Write SRC plus ``labels`` to ``out``.

    Args:
        src: Source dataset root (only read).
        out: Destination directory.
        features: The features to add (replaced when SRC already has them).
        labels: Feature name -> values for every row of SRC, logical shape (N, ...).
        episodes: ``(episode_index, first_row, stop_row)`` of every episode.
        meta: The ``meta/rain`` content of DST.
        extra: Writes further files into DST's ``meta/rain`` directory (the report).
        overwrite: Replace an existing ``out``.

    Returns:
        The absolute path of DST.
    """
    tools = require("lerobot.datasets.dataset_tools")
    require("datasets").disable_progress_bars()
    out = check_output_path(out, overwrite=overwrite)
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    done = False
    try:
        lerobot = open_dataset(src)
        add = {f.name: (_column(labels[f.name], f), f.lerobot_info()) for f in features}
        replace = [f.name for f in features if f.name in lerobot.meta.features]
        tools.modify_features(
            lerobot,
            add_features=add,
            remove_features=replace or None,
            output_dir=tmp,
            repo_id=lerobot.repo_id,
        )
        per_episode = {
            e: {f.name: dstats.numeric_stats(flatten(labels[f.name][a:b], f)) for f in features}
            for e, a, b in episodes
        }
        dstats.write_episode_stats(tmp, per_episode)
        dstats.update_stats_json(tmp, dstats.aggregate(list(per_episode.values())))
        if (src / RAIN_DIR).is_dir():
            shutil.copytree(src / RAIN_DIR, tmp / RAIN_DIR, dirs_exist_ok=True)
        write_rain_meta(tmp, meta)
        extra(tmp / RAIN_DIR)
        shutil.rmtree(tmp / "images", ignore_errors=True)
        done = True
    finally:
        if not done:
            shutil.rmtree(tmp, ignore_errors=True)
    replace_dir(tmp, out)
    return out
