"""Subtask targets named from the data: tracked object masks at the gripper's events.

Without a task registry, segmentation gives grasp and release subtasks with unnamed targets
(:func:`annotators.subtasks.rules_from_events`). The seed boxes name the objects, and their
tracked masks (one per object, in a fixed camera) name the targets:

- **grasp** at the frame the gripper closes: the object that leaves with the gripper, i.e.
  whose mask moves farthest (in its own sizes) from the close to the next release (the arm
  often holds still for a second after closing, so a short window sees nothing move) (the gripper's
  image position is unknown without a calibrated camera; the object it closed on is the one
  that moves with it, and the others stay where they are);
- **release** at the frame the gripper opens: the region under the held object, i.e. the
  other object whose mask covers most of a ``band``-pixel strip below the held object's
  mask (its nearest mask when none does).

Only unnamed targets are filled; a registry's names are kept.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from annotators.subtasks import Segmentation
from dataset_tools.rain_meta import Subtask


def _centroids(masks: NDArray[np.bool_]) -> NDArray[np.float64]:
    """(T, 2) mask centroids (y, x) px, carried forward (and back) over empty frames."""
    t = masks.shape[0]
    area = masks.sum(axis=(1, 2)).astype(np.float64)
    ys = np.arange(masks.shape[1], dtype=np.float64)
    xs = np.arange(masks.shape[2], dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        cy = (masks.sum(axis=2) * ys).sum(axis=1) / area
        cx = (masks.sum(axis=1) * xs).sum(axis=1) / area
    out = np.stack([cy, cx], axis=1)
    seen = np.flatnonzero(area > 0)
    if seen.size == 0:
        return np.full((t, 2), np.nan)
    idx = np.maximum.accumulate(np.where(area > 0, np.arange(t), -1))
    idx[idx < 0] = seen[0]
    return out[idx]


def grasped_object(masks: dict[str, NDArray[np.bool_]], frame: int, until: int) -> str:
    """Name of the object whose mask moves farthest from ``frame`` to ``until``.

    Motion is in object sizes (square root of the mask's largest area): a plate whose
    visible part changes as the arm passes over it shifts its centroid by a few pixels,
    a lifted cube by several of its own widths.

    Args:
        masks: Object name -> (T, H, W) masks of one episode.
        frame: The grasp's interaction frame (the gripper closes).
        until: Last frame looked at (exclusive bound of the hold, clipped to T - 1).
    """
    best, far = "", -1.0
    for name, m in sorted(masks.items()):
        c = _centroids(m)
        stop = int(np.clip(until, frame, len(m) - 1))
        path = c[frame : stop + 1]
        if np.isnan(path).any():
            continue
        size = max(float(m[frame].sum()), float(m.sum(axis=(1, 2)).max()), 1.0) ** 0.5
        moved = float(np.max(np.linalg.norm(path - path[0], axis=1))) / size
        if moved > far:
            best, far = name, moved
    return best


def region_under(masks: dict[str, NDArray[np.bool_]], held: str, frame: int, *,
                 band: int = 4) -> str:  # fmt: skip
    """Name of the object under ``held`` at ``frame`` (the place region of a release).

    The strip of ``band`` pixels below each column of the held object's mask (and the mask
    itself, for a region it overlaps) is scored by how much of it every other object's mask
    covers; with no cover anywhere, the other mask nearest the held one wins.
    """
    from scipy.ndimage import distance_transform_edt

    others = {n: m[frame] for n, m in masks.items() if n != held and m[frame].any()}
    if not others:
        return ""
    h_mask = masks[held][frame] if held in masks else np.zeros_like(next(iter(others.values())))
    if not h_mask.any():
        return min(others)
    strip = h_mask.copy()
    for k in range(1, band + 1):
        strip[k:] |= h_mask[:-k]
    cover = {n: int((m & strip).sum()) for n, m in others.items()}
    if max(cover.values()) > 0:
        return max(sorted(cover), key=lambda n: cover[n])
    dist = distance_transform_edt(~h_mask)
    return min(sorted(others), key=lambda n: float(dist[others[n]].min()))


def name_targets(
    seg: Segmentation,
    masks: dict[str, NDArray[np.bool_]],
    objects: dict[str, int],
) -> Segmentation:
    """``seg`` with its unnamed grasp/release targets (and held objects) named from masks.

    Args:
        seg: One episode's subtasks.
        masks: Object name -> (T, H, W) tracked masks of the episode (one fixed camera).
        objects: Object name -> instance id.
    """
    if not masks:
        return seg
    rows: list[Subtask] = []
    held = ""
    for i, s in enumerate(seg.subtasks):
        target, holding = s.target, s.held_object or held
        if s.action_type == "grasp":
            nxt = [r.interaction_frame for r in seg.subtasks[i + 1 :] if r.action_type == "release"]
            until = nxt[0] if nxt else seg.hand_state.shape[0] - 1
            target = target or grasped_object(masks, s.interaction_frame, until)
            held, holding = target, ""
        elif s.action_type == "release":
            target = target or region_under(masks, holding, s.interaction_frame)
            held = ""
        rows.append(dataclasses.replace(
            s, target=target, target_id=objects.get(target, 0), held_object=holding))  # fmt: skip
    return dataclasses.replace(seg, subtasks=tuple(rows))
