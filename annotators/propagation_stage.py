"""The propagation step of ``rrs annotate``: masks for cameras on the hand, episode by episode.

After the mask stage has tracked a fixed camera, each camera that rides on the hand and
that no tracker could follow is masked from 3-D (:mod:`annotators.mask_propagation`) when
its calibration is known (``meta/rain`` cameras or ``--cameras FILE``) and a tracked fixed
camera has one too. It runs per episode once the episode's labels are in, since it needs
the TCP poses and the named grasp and release subtasks. A camera that cannot be propagated
stays RGB only, and its status says what would change that.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.mask_confidence import MaskConfidence, ViewConfidence
from annotators.mask_propagation import (
    PropagatedObject,
    PropagationConfig,
    learn_colours,
    propagate_episode,
    seed_colours,
)
from annotators.masks import compose_ids, object_bits
from annotators.object_anchors import episode_anchors, episode_holds
from annotators.object_motion import Anchor
from annotators.seeds import BoxSeed
from annotators.track_job import TrackedEpisode
from dataset_tools import schema
from dataset_tools.rain_meta import Subtask


@dataclass(frozen=True)
class PropagationPlan:
    """One moving camera to mask from 3-D: its calibration, the fixed camera whose masks
    place the objects, the moving camera's own seed boxes, the table plane if given."""

    view: str
    calib: dict[str, Any]
    fixed_view: str
    fixed_calib: dict[str, Any]
    seeds: tuple[BoxSeed, ...] = ()
    table_z: float | None = None
    config: PropagationConfig = PropagationConfig()

    def features(self, h: int, w: int, *, bits: bool) -> tuple[schema.LabelFeature, ...]:
        """The id-map feature this camera's masks are written to, and the object-bits one
        when every object id is at most 16."""
        ids = schema.segmentation_feature(self.view, h, w)
        return (ids, schema.object_masks_feature(self.view, h, w)) if bits else (ids,)


@dataclass
class PropagatedView:
    """What a propagated camera got over the episodes: its masks' confidence and, per
    episode, where each object was placed (:class:`~annotators.object_motion.Anchor`)."""

    confidence: ViewConfidence = field(default_factory=ViewConfidence)
    anchors: dict[int, dict[str, Anchor]] = field(default_factory=dict)

    def status(self, plan: PropagationPlan) -> str:
        """The camera's status line, without the confidence part."""
        placed = Counter(a.source for ep in self.anchors.values() for a in ep.values())
        how = ", ".join(f"{n} by {src}" for src, n in sorted(placed.items())) or "none placed"
        return (f"propagated from 3-D ({plan.fixed_view} masks, TCP poses, calibration; "
                f"{len(plan.seeds)} seed boxes; objects: {how})")  # fmt: skip

    def to_meta(self) -> dict[str, Any]:
        """JSON-ready anchors per episode and object: source, centre (m), radius (m)."""
        def one(a: Anchor) -> dict[str, Any]:
            centre = [round(float(c), 4) for c in a.centre]
            return {"source": a.source, "centre": centre, "radius": round(a.radius, 4)}

        return {str(ep): {n: one(a) for n, a in sorted(got.items())}
                for ep, got in sorted(self.anchors.items())}  # fmt: skip


def plan_propagation(candidates: list[str], cameras: dict[str, dict[str, Any]],
                     fixed: list[str], seeds: list[BoxSeed], *, ee_frame: str | None,
                     table_z: float | None = None
                     ) -> tuple[list[PropagationPlan], dict[str, str]]:  # fmt: skip
    """Plans for the moving cameras that can be propagated, and a status for the others.

    Args:
        candidates: Moving cameras left without masks by the mask stage.
        cameras: Camera name -> calibration.
        fixed: Tracked cameras, in order of preference (the naming camera first).
        seeds: Every seed box.
        ee_frame: The robot's EE frame (the frame of ``label.ee_pose``), or None.
        table_z: The table plane's height, if given.

    A moving camera calibrated on a frame other than the EE's stays RGB only: the EE
    poses cannot place it.
    """
    base = [v for v in fixed if (cameras.get(v) or {}).get("mount") == "base"]
    plans, status = [], {}
    for view in candidates:
        calib = cameras.get(view)
        if calib is None:
            status[view] = ("no mask: RGB only (the camera moves with the hand and its pose is "
                            "unknown: give it with --cameras FILE, or track it with "
                            "--mask-tracker sam2 --sam2-path DIR)")  # fmt: skip
            continue
        if ee_frame is not None and calib["mount"] != ee_frame:
            status[view] = (f"no mask: RGB only (the camera is calibrated on "
                            f"{calib['mount']!r}, the EE poses are of {ee_frame!r}: give its "
                            "T_mount_cam in the EE frame with --cameras FILE)")  # fmt: skip
            continue
        if not base:
            status[view] = ("no mask: RGB only (propagating it needs a fixed camera with seed "
                            "boxes and a calibration)")  # fmt: skip
            continue
        own = tuple(s for s in seeds if s.view == view)
        plans.append(PropagationPlan(view, calib, base[0], cameras[base[0]], own, table_z))
    return plans, status


def propagate_view(plan: PropagationPlan, episode: int, *, ee: NDArray[np.floating[Any]],
                   subtasks: list[Subtask], fixed_masks: dict[str, NDArray[np.bool_]],
                   frames: NDArray[np.uint8], fixed_frames: Callable[[], NDArray[np.uint8]],
                   objects: dict[str, int],
                   ) -> tuple[TrackedEpisode, dict[str, Anchor]]:  # fmt: skip
    """One episode of ``plan.view`` masked from 3-D, and where each object was placed.

    An object the fixed camera masks but nothing places gets no mask and confidence 0.

    Args:
        plan: The camera's plan.
        episode: Episode index.
        ee: TCP poses (T, 7) of the episode (``label.ee_pose``).
        subtasks: The episode's subtasks with named targets (its holds).
        fixed_masks: Name -> the fixed camera's masks (T, H, W) of the episode.
        frames: The moving camera's frames (T, H, W, 3).
        fixed_frames: Decodes the fixed camera's frames (for objects with no seed box in
            the moving camera, whose colours are learnt there).
        objects: Object name -> instance id (bits are returned when all are <= 16).
    """
    ee = np.asarray(ee, dtype=np.float64)
    mine = {s.object: (s.frame, s.box) for s in plan.seeds if s.episode == episode}
    holds = episode_holds(subtasks)
    anchors = episode_anchors(fixed_masks, plan.fixed_calib, plan.calib, ee, mine, holds,
                              table_z=plan.table_z)  # fmt: skip
    shading = plan.config.shading
    fixed_rgb: NDArray[np.uint8] | None = None
    todo = []
    for name, anchor in anchors.items():
        if name in mine:
            colours = seed_colours(frames[mine[name][0]], mine[name][1], shading=shading)
        else:
            fixed_rgb = fixed_frames() if fixed_rgb is None else fixed_rgb
            first = int(np.flatnonzero(fixed_masks[name].any(axis=(1, 2)))[0])
            colours = learn_colours(fixed_rgb[first], fixed_masks[name][first], shading=shading)
        todo.append(PropagatedObject(name, anchor, holds.get(name, []), colours))
    got = propagate_episode(frames, plan.calib, ee, todo, config=plan.config)
    n = len(frames)
    for name in sorted(set(fixed_masks) - set(anchors)):
        got.confidence[name] = MaskConfidence(n, 0, n, 0, 0)
    by_id = {objects[n]: m for n, m in got.masks.items()}
    h, w = frames.shape[1:3]
    empty = np.zeros((len(frames), h, w), np.uint8)
    ids = compose_ids(by_id) if by_id else empty
    bits = None
    if max(objects.values(), default=0) <= 16:
        bits = object_bits(by_id) if by_id else empty.astype(np.uint16)
    return TrackedEpisode(episode, ids, bits, got.confidence), anchors
