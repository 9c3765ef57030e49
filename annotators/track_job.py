"""One episode of one camera tracked: the job the mask stage runs, in process or on workers.

The driver decodes the episode's frames and sends them with the seed prompts; the job tracks
every object (:func:`annotators.masks.track_all`), scores each object's masks
(:mod:`annotators.mask_confidence`) and returns the composed id map and per-object bits, so
no per-object boolean stack crosses a process boundary. A tracker runs on workers only when
it says it can be sent to one (class attribute ``runs_in_workers``: the OpenCV tracker is a
frozen dataclass of settings; SAM 2 holds a loaded model and stays in the driver).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from annotators.mask_confidence import ConfidenceRule, MaskConfidence, mask_confidence
from annotators.masks import MaskTracker, ObjectPrompt, compose_ids, object_bits, track_all


@dataclass(frozen=True)
class TrackShared:
    """What every job of a view shares: the tracker, the objects' ids, the rule."""

    tracker: MaskTracker
    objects: dict[str, int]
    rule: ConfidenceRule
    with_bits: bool


@dataclass(frozen=True)
class TrackJob:
    """An episode's frames (T, H, W, 3) uint8 and its seeds as (object, frame, box)."""

    episode: int
    frames: NDArray[np.uint8]
    seeds: tuple[tuple[str, int, tuple[int, int, int, int]], ...]


@dataclass(frozen=True)
class TrackedEpisode:
    """Id maps (T, H, W) uint8, object bits (T, H, W) uint16 or None, and per object (in
    first-seed order) its masks' confidence."""

    episode: int
    ids: NDArray[np.uint8]
    bits: NDArray[np.uint16] | None
    confidence: dict[str, MaskConfidence]


def track_episode(job: TrackJob, shared: TrackShared) -> TrackedEpisode:
    """Track every seeded object of one episode and score its masks."""
    prompts = [ObjectPrompt(shared.objects[o], frame, box) for o, frame, box in job.seeds]
    masks = track_all(shared.tracker, job.frames, prompts)
    first = {o: frame for o, frame, _ in reversed(job.seeds)}  # an object's first seed
    confidence = {o: mask_confidence(masks[shared.objects[o]], frame, rule=shared.rule)
                  for o, frame in first.items()}  # fmt: skip
    bits = object_bits(masks) if shared.with_bits else None
    return TrackedEpisode(job.episode, compose_ids(masks), bits, confidence)


def runs_in_workers(tracker: MaskTracker) -> bool:
    """Whether the tracker may be sent to worker processes (see the module docstring)."""
    return bool(getattr(tracker, "runs_in_workers", False))
