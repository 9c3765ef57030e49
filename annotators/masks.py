"""Target masks for recordings without simulator segmentation: seed boxes -> masks per frame.

A tracker is anything with :meth:`MaskTracker.track` (one object from one box); trackers that
follow several objects at once (SAM 2) also have :meth:`MultiObjectTracker.track_objects`.
Built in: ``opencv`` (:class:`annotators.masks_opencv.OpenCVTracker`, colour and shape
template) and ``sam2`` (:class:`annotators.masks_sam2.Sam2Tracker`, a local SAM 2 checkpoint);
any other class is loaded from ``module:attr`` (:func:`load_tracker`). Per-object masks
become one lossless instance-id map per frame (:func:`compose_ids`) and, since they may
overlap, one bit field per frame (:func:`object_bits`).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from annotators.mask_tracker import MaskTracker, MultiObjectTracker, ObjectPrompt
from annotators.masks_opencv import OpenCVTracker
from rrs.core.errors import ConfigError

__all__ = ["MaskTracker", "MultiObjectTracker", "ObjectPrompt", "OpenCVTracker", "compose_ids",
           "load_tracker", "object_bits", "track_all"]  # fmt: skip


def track_all(
    tracker: MaskTracker, frames: NDArray[np.uint8], prompts: Sequence[ObjectPrompt]
) -> dict[int, NDArray[np.bool_]]:
    """Masks (T, H, W) per object id; several prompts of one id are OR-ed.

    Uses :meth:`MultiObjectTracker.track_objects` when the tracker has it and the ids are
    unique, else one :meth:`MaskTracker.track` call per prompt. Raises
    :class:`ConfigError` when a tracker returns masks of the wrong shape.
    """
    ids = [p.object_id for p in prompts]
    if isinstance(tracker, MultiObjectTracker) and len(set(ids)) == len(ids):
        got = tracker.track_objects(frames, prompts)
        masks = {i: np.asarray(got[i], dtype=bool) for i in ids}
    else:
        masks = {}
        for p in prompts:
            m = np.asarray(tracker.track(frames, seed_frame=p.frame, box=p.box), dtype=bool)
            masks[p.object_id] = masks[p.object_id] | m if p.object_id in masks else m
    for i, m in masks.items():
        if m.shape != frames.shape[:3]:
            raise ConfigError(
                f"mask tracker returned {m.shape} for object {i}, expected {frames.shape[:3]}"
            )
    return masks


def object_bits(masks: dict[int, NDArray[np.bool_]]) -> NDArray[np.uint16]:
    """Per-object masks {id: (T, H, W)} as one bit field (T, H, W) uint16: bit id-1 per id.

    The ``label.object_masks.<view>`` encoding: masks may overlap (an object in front of
    another); ids must be 1..16.
    """
    if not masks:
        raise ConfigError("object_bits needs at least one mask")
    if any(not 0 < i <= 16 for i in masks):
        raise ConfigError(f"object masks hold ids 1..16 (uint16 bits), got {sorted(masks)}")
    out = np.zeros(next(iter(masks.values())).shape, np.uint16)
    for i, m in masks.items():
        out |= m.astype(np.uint16) << np.uint16(i - 1)
    return out


def compose_ids(masks: dict[int, NDArray[np.bool_]]) -> NDArray[np.uint8]:
    """One instance-id map (T, H, W) uint8 from per-object masks {id: (T, H, W)}.

    Where masks overlap, the object with the smaller mask in that frame wins (an object
    lying on a plate stays visible).
    """
    ids = sorted(masks)
    if not ids:
        raise ConfigError("compose_ids needs at least one mask")
    if any(not 0 < i < 256 for i in ids):
        raise ConfigError(f"instance ids must be in 1..255, got {ids}")
    first = masks[ids[0]]
    out = np.zeros(first.shape, np.uint8)
    smallest = np.full(first.shape, np.iinfo(np.int64).max)  # area of the winner so far
    for i in ids:  # ascending ids and a strict "<": a tie goes to the smaller id
        m = masks[i]
        area = m.sum(axis=(1, 2))  # (T,)
        wins = m & (area[:, None, None] < smallest)
        out[wins], smallest[wins] = i, np.broadcast_to(area[:, None, None], m.shape)[wins]
    return out


TRACKERS = ("opencv", "sam2")


def load_tracker(spec: str, *, sam2_path: str | Path | None = None) -> MaskTracker:
    """``"opencv"``, ``"sam2"`` (needs ``sam2_path``) or ``"module:attr"`` (a tracker class
    or factory called with no arguments)."""
    if spec == "opencv":
        return OpenCVTracker()
    if spec == "sam2":
        if sam2_path is None:
            raise ConfigError("--mask-tracker sam2 needs --sam2-path DIR (a local checkpoint)")
        from annotators.masks_sam2 import Sam2Tracker

        return Sam2Tracker(Path(sam2_path))
    module, _, attr = spec.partition(":")
    if not module or not attr:
        raise ConfigError(f"mask tracker {spec!r}: use one of {list(TRACKERS)} or 'module:attr'")
    try:
        factory = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"mask tracker {spec!r} cannot be loaded: {exc}") from exc
    tracker = factory()
    if not callable(getattr(tracker, "track", None)):
        raise ConfigError(f"mask tracker {spec!r} has no track(frames, seed_frame=, box=) method")
    return tracker
