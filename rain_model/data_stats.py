"""Normalisation statistics of a RAIN dataset: from ``meta/stats.json`` or from its columns."""

from __future__ import annotations

from typing import Any

import numpy as np

from rain_model.normalize import NormStats
from rrs.core.errors import DatasetError


def _column(lerobot: Any, key: str) -> np.ndarray:
    data = lerobot.hf_dataset.select_columns([key]).with_format("numpy")[key]
    return np.asarray(data, dtype=np.float64).reshape(len(data), -1)


def _mean_std(lerobot: Any, key: str) -> tuple[np.ndarray, np.ndarray]:
    stats = (lerobot.meta.stats or {}).get(key)
    if stats is not None and "mean" in stats and "std" in stats:
        return np.asarray(stats["mean"], float).ravel(), np.asarray(stats["std"], float).ravel()
    if key not in lerobot.features:
        raise DatasetError(f"feature {key!r} is missing from the dataset at {lerobot.root}")
    col = _column(lerobot, key)
    return col.mean(axis=0), col.std(axis=0)


def _per_axis(mean: np.ndarray, std: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pool (N*3,) waypoint statistics into (3,) per-axis mean and std."""
    m, s = mean.reshape(-1, 3), std.reshape(-1, 3)
    axis_mean = m.mean(axis=0)
    axis_var = (s**2 + m**2).mean(axis=0) - axis_mean**2
    return axis_mean, np.sqrt(np.maximum(axis_var, 0.0))


def dataset_norm_stats(lerobot: Any) -> NormStats:
    """Mean/std of ``observation.state``, ``action`` and the ``label.plan`` waypoints.

    The dataset's own statistics (``meta/stats.json``) are used where present; a feature
    without them is measured from its parquet column.

    Args:
        lerobot: An opened ``LeRobotDataset``.
    """
    state_mean, state_std = _mean_std(lerobot, "observation.state")
    action_mean, action_std = _mean_std(lerobot, "action")
    plan_mean, plan_std = _per_axis(*_mean_std(lerobot, "label.plan"))
    return NormStats(
        state_mean=state_mean.astype(np.float32),
        state_std=state_std.astype(np.float32),
        action_mean=action_mean.astype(np.float32),
        action_std=action_std.astype(np.float32),
        plan_mean=plan_mean.astype(np.float32),
        plan_std=plan_std.astype(np.float32),
    )
