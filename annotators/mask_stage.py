"""The mask stage of ``rrs annotate``: seed boxes -> instance-id maps for whole episodes.

For every camera view that has seeds (and, unless told to replace it, no simulator
segmentation), each episode's frames are decoded, every seeded object is tracked with the
configured :class:`~annotators.masks.MaskTracker`, and the masks are composed into one id
map per frame. Episodes without a seed for the view get all-background maps.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.frames import episode_frames
from annotators.masks import MaskTracker, compose_ids
from annotators.seeds import BoxSeed
from annotators.source import SourceDataset
from dataset_tools import schema
from rrs.errors import ConfigError


class MaskMode(enum.Enum):
    """What to do with box seeds for a camera that already has segmentation."""

    AUTO = "auto"  # keep the simulator segmentation, track only cameras without it
    TRACK = "track"  # replace it with tracked masks (benchmarks, checking the tracker)


@dataclass
class MaskResult:
    """New segmentation features, their id maps (N, H, W) per feature, and a status per view."""

    features: tuple[schema.LabelFeature, ...] = ()
    labels: dict[str, NDArray[np.uint8]] = field(default_factory=dict)
    status: dict[str, str] = field(default_factory=dict)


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


def track_view(
    source: SourceDataset,
    view: str,
    seeds: list[BoxSeed],
    objects: dict[str, int],
    tracker: MaskTracker,
    *,
    progress: Any = None,
) -> NDArray[np.uint8]:
    """Id maps (N, H, W) uint8 of ``view`` for every row of the dataset.

    Args:
        source: The dataset.
        view: Camera name.
        seeds: Seeds of this view (any episodes).
        objects: Object name -> instance id.
        tracker: The mask tracker.
        progress: Optional callable advanced by one per tracked episode.
    """
    h, w = source.image_size(view)
    n = sum(s.length for s in source.episodes)
    out = np.zeros((n, h, w), dtype=np.uint8)
    for span in source.episodes:
        mine = [s for s in seeds if s.episode == span.index]
        if not mine:
            continue
        frames = episode_frames(source.lerobot, span.index, view)
        masks: dict[int, NDArray[np.bool_]] = {}
        for seed in mine:
            m = np.asarray(tracker.track(frames, seed_frame=seed.frame, box=seed.box), dtype=bool)
            if m.shape != frames.shape[:3]:
                raise ConfigError(f"mask tracker returned {m.shape}, expected {frames.shape[:3]}")
            oid = objects[seed.object]
            masks[oid] = masks[oid] | m if oid in masks else m
        out[span.start : span.stop] = compose_ids(masks)
        if progress is not None:
            progress()
    return out


def build_masks(source: SourceDataset, seeds: Iterable[BoxSeed], objects: dict[str, int],
                tracker: MaskTracker | None, *, mode: MaskMode, tracker_name: str,
                progress: bool = False) -> MaskResult:  # fmt: skip
    """Id maps for every camera that has seeds (see :class:`MaskMode`); status for all."""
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
            out.status[view] = "none (no segmentation, no seed boxes)"
            continue
        episodes = len({s.episode for s in mine})
        with tqdm(total=episodes, desc=f"masks {view}", unit="ep", disable=not progress) as bar:
            feat = schema.segmentation_feature(view, *source.image_size(view))
            out.labels[feat.name] = track_view(source, view, mine, objects, tracker,
                                               progress=lambda: bar.update(1))  # fmt: skip
        out.features += (feat,)
        out.status[view] = f"tracked from {len(mine)} seed boxes ({tracker_name})"
    return out
