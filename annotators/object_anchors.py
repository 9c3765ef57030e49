"""Each object's 3-D anchor and holds in one episode, from a fixed view, seeds and events.

See :mod:`annotators.object_motion` for the cues and their order. The fixed view gives every
object's ray (through its mask's centroid, at a frame before its first grasp) and, with a
depth, its radius; a seed box of the moving view gives a second ray and a better radius;
the episode's grasp and release subtasks give the holds. A table plane not given is taken
as the median bottom (centre z minus radius) of the objects anchored by a grasp or by two
views, or, with none, as the robot's base plane ``z = 0``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.mask_propagation import Box
from annotators.object_motion import Anchor, Hold, closest_point, on_plane
from dataset_tools.cameras import camera_in_base, pixel_ray
from dataset_tools.rain_meta import Subtask

#: Rays further apart than this (m) do not see the same object (a wrong seed or view).
MAX_RAY_GAP_M = 0.05


def episode_holds(subtasks: list[Subtask]) -> dict[str, list[Hold]]:
    """Object name -> its holds: from each grasp of it to the next release it is held in."""
    holds: dict[str, list[Hold]] = {}
    rows = sorted(subtasks, key=lambda s: s.interaction_frame)
    for i, s in enumerate(rows):
        if s.action_type != "grasp" or not s.target:
            continue
        later = (r.interaction_frame for r in rows[i + 1 :]
                 if r.held_object == s.target and r.action_type == "release")  # fmt: skip
        release = next(later, None)
        holds.setdefault(s.target, []).append(Hold(s.interaction_frame, release))
    return holds


def _depth(point: NDArray[np.float64], cam_in_base: NDArray[np.float64]) -> float:
    """Distance (m) of a base-frame point along a camera's optical axis."""
    base_in_cam = np.linalg.inv(cam_in_base)
    return float(base_in_cam[2, :3] @ point + base_in_cam[2, 3])


def _ray_gap(p: NDArray[np.float64], o: NDArray[np.float64], d: NDArray[np.float64]) -> float:
    """Distance (m) of a point from a ray's line."""
    return float(np.linalg.norm(np.cross(p - o, d)))


def episode_anchors(fixed_masks: dict[str, NDArray[np.bool_]], fixed_calib: dict[str, Any],
                    moving_calib: dict[str, Any], ee: NDArray[np.float64],
                    moving_seeds: dict[str, tuple[int, Box]],
                    holds: dict[str, list[Hold]], *,
                    table_z: float | None = None) -> dict[str, Anchor]:  # fmt: skip
    """Object name -> anchor for every object the fixed view masks before its first grasp.

    Args:
        fixed_masks: Name -> the fixed view's masks (T, H, W) of the episode.
        fixed_calib: The fixed view's calibration (mounted on the base).
        moving_calib: The moving view's calibration (mounted on the TCP).
        ee: TCP poses (T, 7), base frame.
        moving_seeds: Name -> (episode frame, box) of the moving view's seed.
        holds: Name -> holds (:func:`episode_holds`).
        table_z: The table plane's height (m, base frame), or None: estimated.
    """
    fixed_pose = camera_in_base(fixed_calib)
    fx_f, fx_m = float(fixed_calib["fx"]), float(moving_calib["fx"])
    rays: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], float]] = {}
    for name, m in fixed_masks.items():
        first = holds[name][0].grasp if holds.get(name) else len(m)
        shown = np.flatnonzero(m[:first].any(axis=(1, 2)))
        if len(shown):
            ys, xs = np.nonzero(m[shown[0]])
            o, d = pixel_ray(fixed_calib, xs.mean() + 0.5, ys.mean() + 0.5)
            rays[name] = (o, d, float(len(xs)))
    centres: dict[str, tuple[NDArray[np.float64], str]] = {}
    for name, (o, d, _) in rays.items():
        if holds.get(name):
            centres[name] = (np.asarray(ee[holds[name][0].grasp, :3], dtype=float), "grasp")
        elif name in moving_seeds:
            frame, (x0, y0, x1, y1) = moving_seeds[name]
            pose = (ee[frame, :3], ee[frame, 3:])
            ow, dw = pixel_ray(moving_calib, (x0 + x1) / 2, (y0 + y1) / 2, pose)
            c = closest_point(o, d, ow, dw)
            if c is not None and _ray_gap(c, o, d) <= MAX_RAY_GAP_M / 2:
                centres[name] = (c, "two views")

    w_m, h_m = float(moving_calib["width"]), float(moving_calib["height"])

    def radius(name: str, c: NDArray[np.float64]) -> float:
        """From the moving view's box, unless the image border cuts it; else the fixed view's
        mask area."""
        box = moving_seeds[name][1] if name in moving_seeds else None
        if box is not None and box[0] > 0 and box[1] > 0 and box[2] < w_m and box[3] < h_m:
            frame, (x0, y0, x1, y1) = moving_seeds[name]
            pose = camera_in_base(moving_calib, (ee[frame, :3], ee[frame, 3:]))
            return 0.5 * float(np.sqrt((x1 - x0) * (y1 - y0))) * _depth(c, pose) / fx_m
        return float(np.sqrt(rays[name][2] / np.pi)) * _depth(c, fixed_pose) / fx_f

    anchors = {n: Anchor(c, radius(n, c), src) for n, (c, src) in centres.items()}
    plane = "table plane"
    if table_z is None and anchors:
        table_z = float(np.median([a.centre[2] - a.radius for a in anchors.values()]))
    elif table_z is None:
        table_z, plane = 0.0, "base plane"
    for name, (o, d, _) in rays.items():
        if name in anchors:
            continue
        c = on_plane(o, d, table_z)
        if c is None:
            continue
        lifted = on_plane(o, d, table_z + radius(name, c))
        c = c if lifted is None else lifted
        anchors[name] = Anchor(c, radius(name, c), plane)
    return anchors
