"""The mask stage of ``rrs annotate``: seed boxes -> instance-id maps for whole episodes.

For every camera view that has seeds (and, unless told to replace it, no simulator
segmentation), each episode's frames are decoded, every seeded object is tracked with the
configured :class:`~annotators.masks.MaskTracker` (all objects of an episode in one call for
trackers that can), and the masks are composed into one id map per frame; the per-object
masks are kept too (:class:`ViewMasks`, for naming targets). Episodes without a seed for
the view get all-background maps.
"""

from __future__ import annotations

import enum
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.frames import episode_frames
from annotators.mask_confidence import (
    DEFAULT_RULE,
    ConfidenceRule,
    MaskConfidence,
    ViewConfidence,
)
from annotators.masks import MaskTracker
from annotators.seeds import BoxSeed
from annotators.source import SourceDataset
from annotators.track_job import TrackJob, TrackShared, runs_in_workers, track_episode
from dataset_tools import schema
from dataset_tools.engine import Engine, run_ordered
from rrs.core.errors import ConfigError


class MaskMode(enum.Enum):
    """What to do with box seeds for a camera that already has segmentation."""

    AUTO = "auto"  # keep the simulator segmentation, track only cameras without it
    TRACK = "track"  # replace it with tracked masks (benchmarks, checking the tracker)


@dataclass
class MaskResult:
    """New mask features and their values (N, H, W) per feature, the tracked masks per view,
    a status per view, and the confidence of views masked later (propagated, per episode:
    :mod:`annotators.propagation_stage`)."""

    features: tuple[schema.LabelFeature, ...] = ()
    labels: dict[str, NDArray[Any]] = field(default_factory=dict)
    status: dict[str, str] = field(default_factory=dict)
    tracked: dict[str, ViewMasks] = field(default_factory=dict)
    propagated: dict[str, ViewConfidence] = field(default_factory=dict)


def check_seeds(seeds: Iterable[BoxSeed], source: SourceDataset, objects: dict[str, int]) -> None:
    """Raise :class:`ConfigError` for a seed naming an unknown view, episode, frame or object."""
    spans = {s.index: s for s in source.episodes}
    for seed in seeds:
        where = f"box seed {seed}"
        if seed.view not in source.views:
            raise ConfigError(
                f"{where}: view {seed.view!r} is not a camera; cameras: {list(source.views)}"
            )
        if seed.episode not in spans:
            raise ConfigError(f"{where}: episode {seed.episode} is not in {source.root}")
        if not 0 <= seed.frame < spans[seed.episode].length:
            raise ConfigError(f"{where}: frame {seed.frame} is outside the episode")
        if seed.object not in objects:
            raise ConfigError(
                f"{where}: object {seed.object!r} does not exist; known objects: {sorted(objects)}"
            )
        seed.check_inside(*source.image_size(seed.view), where=where)


@dataclass(frozen=True)
class ViewMasks:
    """Tracked masks of one camera for every dataset row.

    Attributes:
        view: Camera name.
        ids: Instance-id maps (N, H, W) uint8 (overlaps resolved by :func:`compose_ids`).
        bits: Per-object masks (N, H, W) uint16, bit id-1 per object (they may overlap), or
            ``None`` when an id is above 16.
        confidence: Object name -> its masks' confidence over every tracked episode
            (:mod:`annotators.mask_confidence`).
        untrusted: (episode, object, confidence) of every episode's object whose masks are
            below the rule's ``trusted`` fraction of plausible frames.
    """

    view: str
    ids: NDArray[np.uint8]
    bits: NDArray[np.uint16] | None
    confidence: dict[str, MaskConfidence] = field(default_factory=dict)
    untrusted: list[tuple[int, str, float]] = field(default_factory=list)

    def episode_masks(self, start: int, stop: int, objects: dict[str, int]
                      ) -> dict[str, NDArray[np.bool_]]:  # fmt: skip
        """Object name -> (T, H, W) masks of rows start..stop-1 (from the bits if stored)."""
        out = {}
        for name, oid in objects.items():
            if self.bits is not None and oid <= 16:
                m = (self.bits[start:stop] >> np.uint16(oid - 1)) & 1 > 0
            else:
                m = self.ids[start:stop] == oid
            if m.any():
                out[name] = m
        return out


def track_view(
    source: SourceDataset,
    view: str,
    seeds: list[BoxSeed],
    objects: dict[str, int],
    tracker: MaskTracker,
    *,
    progress: Any = None,
    rule: ConfidenceRule = DEFAULT_RULE,
    engine: Engine | None = None,
) -> ViewMasks:
    """Tracked masks of ``view`` for every row of the dataset (background where unseeded).

    Args:
        source: The dataset.
        view: Camera name.
        seeds: Seeds of this view (any episodes).
        objects: Object name -> instance id.
        tracker: The mask tracker.
        progress: Optional callable advanced by one per tracked episode.
        rule: What counts as a plausible mask (the confidence figures).
        engine: Where the episodes are tracked, when the tracker can run on workers
            (:func:`annotators.track_job.runs_in_workers`); the same masks either way.
            None: in this process.
    """
    h, w = source.image_size(view)
    n = sum(s.length for s in source.episodes)
    ids = np.zeros((n, h, w), dtype=np.uint8)
    with_bits = all(objects[s.object] <= 16 for s in seeds)
    bits = np.zeros((n, h, w), dtype=np.uint16) if with_bits else None
    spans = {s.index: s for s in source.episodes}

    def jobs() -> Iterator[TrackJob]:  # frames decoded as the engine asks for them
        for span in source.episodes:
            mine = tuple((s.object, s.frame, s.box) for s in seeds if s.episode == span.index)
            if mine:
                yield TrackJob(span.index, episode_frames(source.dataset, span.index, view), mine)

    shared = TrackShared(tracker, objects, rule, with_bits)
    scores = ViewConfidence()
    where = engine if engine is not None and runs_in_workers(tracker) else Engine()
    for got in run_ordered(track_episode, jobs(), shared, engine=where):
        span = spans[got.episode]
        ids[span.start : span.stop] = got.ids
        if bits is not None and got.bits is not None:
            bits[span.start : span.stop] = got.bits
        scores.add(got.episode, got.confidence, rule=rule)
        if progress is not None:
            progress()
    return ViewMasks(view, ids, bits, dict(sorted(scores.objects.items())), scores.untrusted)


#: Words in a camera's name that say it rides on the hand (when ``meta/rain`` has no mount).
MOVING_WORDS = ("wrist", "hand", "gripper", "eye_in_hand")


def moving_views(views: Iterable[str], cameras: dict[str, Any]) -> set[str]:
    """The cameras that move with the hand: mounted on the robot in ``meta/rain`` cameras,
    or, unrecorded, named like a wrist camera (:data:`MOVING_WORDS`)."""
    out = set()
    for v in views:
        mount = (cameras.get(v) or {}).get("mount")
        if (mount is not None and mount != "base") or (
                mount is None and any(w in v.lower() for w in MOVING_WORDS)):  # fmt: skip
            out.add(v)
    return out


def build_masks(source: SourceDataset, seeds: Iterable[BoxSeed], objects: dict[str, int],
                tracker: MaskTracker | None, *, mode: MaskMode, tracker_name: str,
                progress: bool = False, moving: Iterable[str] = (),
                engine: Engine | None = None) -> MaskResult:  # fmt: skip
    """Id maps for every camera that has seeds (see :class:`MaskMode`); status for all.

    ``engine`` tracks the episodes of a view in parallel when the tracker can be sent to
    workers (the OpenCV tracker; the masks are the same).

    A camera in ``moving`` is tracked only by a tracker that says it follows a moving camera
    (``follows_moving_camera``, :class:`annotators.mask_tracker.MaskTracker`); otherwise
    (the OpenCV template: a moving camera sees the object change) it stays RGB only, and
    says so.
    """
    moving = set(moving)
    from tqdm import tqdm

    seeds = list(seeds)
    out = MaskResult()
    for view in source.views:
        mine = [s for s in seeds if s.view == view]
        if source.has_segmentation(view) and (not mine or mode is MaskMode.AUTO):
            ignored = f" ({len(mine)} seeds ignored)" if mine else ""
            out.status[view] = "simulator segmentation passed through" + ignored
            continue
        if not mine or tracker is None:
            out.status[view] = "no mask: RGB only (no segmentation, no seed boxes)"
            continue
        if view in moving and not getattr(tracker, "follows_moving_camera", False):
            out.status[view] = (f"no mask: RGB only ({len(mine)} seed boxes not tracked: the "
                                f"camera moves with the hand and {tracker_name} cannot follow "
                                "it; --mask-tracker sam2 --sam2-path DIR tracks it)")  # fmt: skip
            continue
        episodes = len({s.episode for s in mine})
        with tqdm(total=episodes, desc=f"masks {view}", unit="ep", disable=not progress) as bar:
            feat = schema.segmentation_feature(view, *source.image_size(view))
            got = track_view(source, view, mine, objects, tracker, engine=engine,
                             progress=lambda: bar.update(1))  # fmt: skip
        out.tracked[view] = got
        out.labels[feat.name] = got.ids
        out.features += (feat,)
        if got.bits is not None:  # each object's own mask, for the mask-overlap rule
            bits = schema.object_masks_feature(view, *source.image_size(view))
            out.labels[bits.name] = got.bits
            out.features += (bits,)
        out.status[view] = f"tracked from {len(mine)} seed boxes ({tracker_name})" + trust_text(
            got.confidence, got.untrusted)
    return out


def trust_text(confidence: dict[str, MaskConfidence], untrusted: list[tuple[int, str, float]]
               ) -> str:  # fmt: skip
    """``; confidence ...`` of a view's status: the least trusted object, and the untrusted."""
    if not confidence:
        return ""
    name, low = min(confidence.items(), key=lambda kv: kv[1].confidence)
    text = f"; mask confidence {low.confidence:.2f} at worst ({name})"
    if untrusted:
        worst = ", ".join(f"{o} in episode {e} ({c:.2f})" for e, o, c in untrusted[:3])
        more = f" and {len(untrusted) - 3} more" if len(untrusted) > 3 else ""
        text += f"; NOT TRUSTED: {worst}{more} (see meta/rain label_params.mask_confidence)"
    return text


def mask_confidence_meta(result: MaskResult) -> dict[str, Any]:
    """``label_params`` entry ``mask_confidence``: per view its status and, tracked, per
    object the confidence figures and the untrusted (episode, object)."""
    if not result.tracked and not result.propagated:
        return {}
    out: dict[str, Any] = {}
    for view, status in sorted(result.status.items()):
        out[view] = {"status": status}
        scores = result.propagated.get(view)
        if view in result.tracked:
            m = result.tracked[view]
            scores = ViewConfidence(m.confidence, m.untrusted)
        if scores is not None:
            out[view]["objects"] = {o: c.to_dict() for o, c in sorted(scores.objects.items())}
            out[view]["untrusted"] = [{"episode": e, "object": o, "confidence": c}
                                      for e, o, c in scores.untrusted]  # fmt: skip
    return {"mask_confidence": out}


def naming_view(result: MaskResult, seeds: Iterable[BoxSeed], view: str | None) -> ViewMasks | None:
    """The tracked masks that name targets: ``view``, else the view with the most seeds."""
    if view is not None:
        if view not in result.tracked:
            raise ConfigError(
                f"naming view {view!r} has no tracked masks; tracked: {sorted(result.tracked)}"
            )
        return result.tracked[view]
    if not result.tracked:
        return None
    count = Counter(s.view for s in seeds if s.view in result.tracked)
    return result.tracked[max(sorted(result.tracked), key=lambda v: count[v])]
