"""Per-frame mask statistics from the segmentation maps: pixel counts per instance id.

The maps come from :func:`dataset_tools.segmentation.read_segmentation` ((T, H, W) uint8).

A target mask is ``map == target_id`` (docs/data-contract.md); the candidate rules need its
pixel count over all views and the fraction of it inside the current object's mask. With
instance-id maps every pixel has one id, so two different instances never share a pixel:
the overlap fraction is 1 for the current object itself and 0 for every other instance.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from rrs.errors import DatasetError

IDS = 256  # uint8 instance ids


def pixel_counts(views: Sequence[NDArray[np.uint8]], *, where: str = "") -> NDArray[np.int64]:
    """Pixel count per id (T, 256), summed over views; zeros when there is no view.

    Args:
        views: Per view, the (T, H, W) uint8 instance-id maps.
        where: Prefix of error messages (episode).
    """
    frames = len(views[0]) if len(views) else 0
    out = np.zeros((frames, IDS), dtype=np.int64)
    for v, maps in enumerate(views):
        if len(maps) != frames:
            raise DatasetError(f"{where}: view {v} has {len(maps)} frames, expected {frames}")
        flat = np.asarray(maps, dtype=np.uint8).reshape(frames, -1).astype(np.int64)
        flat += np.arange(frames)[:, None] * IDS
        out += np.bincount(flat.ravel(), minlength=frames * IDS).reshape(frames, IDS)
    return out


def overlap_fractions(counts: NDArray[np.int64], current_id: int) -> dict[int, float]:
    """Fraction of each id's mask inside the current object's mask (instance maps)."""
    if current_id <= 0 or counts[current_id] == 0:
        return {}
    return {current_id: 1.0}
