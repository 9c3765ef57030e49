"""Per-frame mask statistics from the segmentation maps: pixel counts per instance id.

A target mask is ``map == target_id`` (DESIGN.md section 4); the candidate rules need its
pixel count over all views and the fraction of it inside the current object's mask. With
instance-id maps every pixel has one id, so two different instances never share a pixel:
the overlap fraction is 1 for the current object itself and 0 for every other instance.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from rrs._optional import require
from rrs.errors import DatasetError

IDS = 256  # uint8 instance ids


def decode_ids(png: bytes, *, where: str = "") -> NDArray[np.uint8]:
    """(H, W) instance ids of a PNG stored lerobot-style (id in every channel)."""
    image = require("PIL.Image")
    try:
        arr = np.asarray(image.open(io.BytesIO(png)))
    except (OSError, ValueError) as exc:
        raise DatasetError(f"{where}: segmentation PNG cannot be decoded: {exc}") from exc
    return arr[..., 0] if arr.ndim == 3 else arr


def pixel_counts(views: Sequence[Sequence[bytes]], *, where: str = "") -> NDArray[np.int64]:
    """Pixel count per id (T, 256), summed over views; zeros when there is no view.

    Args:
        views: Per view, per frame, the PNG bytes.
        where: Prefix of error messages (episode).
    """
    frames = len(views[0]) if views else 0
    out = np.zeros((frames, IDS), dtype=np.int64)
    for v, pngs in enumerate(views):
        if len(pngs) != frames:
            raise DatasetError(f"{where}: view {v} has {len(pngs)} frames, expected {frames}")
        for t, png in enumerate(pngs):
            ids = decode_ids(png, where=f"{where} frame {t}")
            out[t] += np.bincount(ids.ravel(), minlength=IDS)
    return out


def overlap_fractions(counts: NDArray[np.int64], current_id: int) -> dict[int, float]:
    """Fraction of each id's mask inside the current object's mask (instance maps)."""
    if current_id <= 0 or counts[current_id] == 0:
        return {}
    return {current_id: 1.0}
