"""Per-frame mask statistics from the segmentation maps: pixel counts per instance id.

The maps come from :func:`dataset_tools.segmentation.read_segmentation` ((T, H, W) uint8).

A target mask is ``map == target_id`` (docs/data-contract.md); the candidate rules need its
pixel count over all views and the fraction of it inside the current object's mask. With
instance-id maps every pixel has one id, so two different instances never share a pixel:
the overlap fraction is 1 for the current object itself and 0 for every other instance
(:func:`overlap_fractions`), and a target hidden behind or under the held object is never
rejected. The rule is therefore computed from each object's *own* mask where the dataset
stores them, ``label.object_masks.<view>`` (uint16, bit id-1 per object, masks may overlap:
amodal from a simulator, or the per-object tracked masks ``rrs annotate`` writes):
:func:`object_overlaps`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import DatasetError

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


#: Object ids a ``label.object_masks.<view>`` bit field can hold.
OBJECT_MASK_IDS = 16


@dataclass(frozen=True)
class ObjectOverlaps:
    """Per-frame areas and pairwise intersections of per-object masks, over all views.

    Attributes:
        areas: Object id -> (T,) pixel count of its own mask.
        inter: (target id, current id) -> (T,) pixels in both masks.
    """

    areas: dict[int, NDArray[np.int64]]
    inter: dict[tuple[int, int], NDArray[np.int64]]

    def fractions(self, t: int, current_id: int) -> dict[int, float]:
        """Fraction of each object's mask inside the current object's mask at frame ``t``."""
        out: dict[int, float] = {}
        if current_id not in self.areas or self.areas[current_id][t] == 0:
            return out
        for k, area in self.areas.items():
            if area[t] > 0:
                both = area[t] if k == current_id else self.inter[(k, current_id)][t]
                out[k] = float(both) / float(area[t])
        return out


def object_overlaps(views: Sequence[NDArray[np.uint16]], ids: Iterable[int], *,
                    where: str = "") -> ObjectOverlaps:  # fmt: skip
    """Areas and pairwise intersections (T,) of the objects ``ids`` (1..16).

    Args:
        views: Per view, the (T, H, W) uint16 object-mask bit fields (bit id-1 per object).
        ids: Object ids to measure (targets and held objects).
        where: Prefix of error messages (episode).
    """
    ids = sorted({int(i) for i in ids if 0 < int(i) <= OBJECT_MASK_IDS})
    frames = len(views[0]) if len(views) else 0
    areas: dict[int, NDArray[np.int64]] = {i: np.zeros(frames, np.int64) for i in ids}
    inter: dict[tuple[int, int], NDArray[np.int64]] = {
        (a, b): np.zeros(frames, np.int64) for a in ids for b in ids if a != b
    }
    for v, bits in enumerate(views):
        if len(bits) != frames:
            raise DatasetError(f"{where}: object masks of view {v} have {len(bits)} frames, "
                               f"expected {frames}")  # fmt: skip
        flat = np.asarray(bits, dtype=np.uint16).reshape(frames, -1)
        own = {i: (flat >> np.uint16(i - 1)) & np.uint16(1) > 0 for i in ids}
        for i in ids:
            areas[i] += own[i].sum(axis=1)
        for a, b in inter:
            if a < b:
                both = (own[a] & own[b]).sum(axis=1)
                inter[(a, b)] += both
                inter[(b, a)] += both
    return ObjectOverlaps(areas, inter)
