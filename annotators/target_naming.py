"""Subtask targets named from the data: tracked object masks at the gripper's events.

Without a task registry, segmentation gives grasp and release subtasks with unnamed targets
(:func:`annotators.subtasks.rules_from_events`). The seed boxes name the objects, and their
tracked masks (one per object, in a fixed camera) name the targets:

- **grasp** at the frame the gripper closes: the object that leaves with the gripper, i.e.
  whose place (its mask at the close) stays changed in the image through the second half
  of the hold, until the next release (the gripper's image position is unknown without a
  calibrated camera; the object it closed on is the one that leaves, and the others stay
  where they are, changed only while the arm passes over them);
- **release** at the frame the gripper opens: the region the held object was put on, i.e.
  the other object whose mask covers most of the pixels that changed since the grasp and
  stay changed once the arm has left (the held object lying there); when nothing changed,
  the object under the held one's mask.

Only unnamed targets are filled; a registry's names are kept.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from annotators.subtasks import Segmentation
from dataset_tools.rain_meta import Subtask


def _window(start: int, stop: int) -> range:
    """The second half of frames ``start``..``stop``: the arm has moved on by then."""
    return range(start + (stop - start) // 2, stop + 1)


def _lasting_change(frames: NDArray[np.uint8], ref: int, start: int, stop: int
                    ) -> NDArray[np.int16]:  # fmt: skip
    """Per pixel (H, W), the smallest largest-RGB-channel difference from frame ``ref`` over
    :func:`_window`: what changed and stayed changed (the arm passing over a pixel changes
    it for a while only)."""
    ref_img = frames[ref].astype(np.int16)
    lo = np.full(frames.shape[1:3], 255, np.int16)
    for t in _window(start, stop):
        lo = np.minimum(lo, np.abs(frames[t].astype(np.int16) - ref_img).max(axis=-1))
    return lo


def grasped_object(masks: dict[str, NDArray[np.bool_]], frames: NDArray[np.uint8], frame: int,
                   until: int) -> str:  # fmt: skip
    """Name of the object whose place is left empty from ``frame`` until ``until``.

    Each object's pixels at the close (its last mask at or before ``frame``) are compared
    with the same pixels through the second half of the hold (:func:`_lasting_change`,
    mean over the pixels): the grasped object leaves its place, the others are changed
    only while the arm passes over them. This reads the image, not the later masks: a
    small object carried in the fingers is often lost by the tracker.

    Args:
        masks: Object name -> (T, H, W) masks of one episode.
        frames: The episode's RGB frames (T, H, W, 3) of the masks' camera.
        frame: The grasp's interaction frame (the gripper closes).
        until: Last frame looked at (the next release; clipped to T - 1).
    """
    best, score = "", -1.0
    stop = int(np.clip(until, frame, len(frames) - 1))
    for name, m in sorted(masks.items()):
        seen = np.flatnonzero(m[: frame + 1].any(axis=(1, 2)))
        if seen.size == 0:
            continue
        at = int(seen[-1])
        change = float(_lasting_change(frames, at, frame, stop)[m[at]].mean())
        if change > score:
            best, score = name, change
    return best


def placed_on(masks: dict[str, NDArray[np.bool_]], frames: NDArray[np.uint8], held: str, *,
              since: int, frame: int, until: int, tau: int = 40) -> str:  # fmt: skip
    """Name of the object the held one was put on at ``frame`` (a release).

    While the tracker has the held object (2 px or more of its mask at ``frame``), the
    object under its mask (:func:`region_under`). When it lost it (a small object in the
    fingers), the image tells: the pixels that differ by more than ``tau`` from the grasp
    frame ``since`` (the place still empty) and are within ``tau`` of the held object's
    colour (its median at the grasp) in at least half the frames of the second half of
    ``frame``..``until`` are the object lying at its place; the other object whose mask at
    the grasp covers most of them is the place (:func:`region_under` again when fewer than
    2 such pixels).

    Args:
        masks: Object name -> (T, H, W) masks of one episode.
        frames: The episode's RGB frames (T, H, W, 3).
        held: The released object.
        since: The held object's grasp frame.
        frame: The release frame (the gripper opens).
        until: Last frame looked at.
        tau: Colour difference (8-bit, largest channel) of a changed pixel.
    """
    m = masks.get(held)
    if m is None or m[frame].sum() >= 2 or not m[since].any():
        return region_under(masks, held, frame)
    colour = np.median(frames[since][m[since]].astype(np.int16), axis=0).astype(np.int16)
    ref = frames[since].astype(np.int16)
    window = _window(frame, int(np.clip(until, frame, len(frames) - 1)))
    votes = np.zeros(frames.shape[1:3], np.int32)
    for t in window:
        img = frames[t].astype(np.int16)
        votes += (np.abs(img - ref).max(axis=-1) > tau) & (np.abs(img - colour).max(axis=-1) < tau)
    lying = 2 * votes >= len(window)
    cover = {n: int((o[since] & lying).sum()) for n, o in masks.items() if n != held}
    if cover and max(cover.values()) >= 2:
        return max(sorted(cover), key=lambda n: cover[n])
    return region_under(masks, held, frame)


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
    frames: NDArray[np.uint8],
    objects: dict[str, int],
) -> Segmentation:
    """``seg`` with its unnamed grasp/release targets (and held objects) named from masks.

    Args:
        seg: One episode's subtasks.
        masks: Object name -> (T, H, W) tracked masks of the episode (one fixed camera).
        frames: The episode's RGB frames (T, H, W, 3) of that camera.
        objects: Object name -> instance id.
    """
    if not masks:
        return seg
    rows: list[Subtask] = []
    held, since, end = "", 0, seg.hand_state.shape[0] - 1
    for i, s in enumerate(seg.subtasks):
        target, holding = s.target, s.held_object or held
        later = seg.subtasks[i + 1 :]
        if s.action_type == "grasp":
            nxt = [r.interaction_frame for r in later if r.action_type == "release"]
            until = nxt[0] if nxt else end
            target = target or grasped_object(masks, frames, s.interaction_frame, until)
            held, holding, since = target, "", s.interaction_frame
        elif s.action_type == "release":
            nxt = [r.interaction_frame for r in later if r.action_type == "grasp"]
            target = target or placed_on(
                masks,
                frames,
                holding,
                since=since,
                frame=s.interaction_frame,
                until=s.interaction_frame + ((nxt[0] if nxt else end) - s.interaction_frame) // 2,
            )
            held = ""
        rows.append(dataclasses.replace(
            s, target=target, target_id=objects.get(target, 0), held_object=holding))  # fmt: skip
    return dataclasses.replace(seg, subtasks=tuple(rows))
