"""Drawing labels into camera images: tinted target masks and projected 3D overlays.

Every 3D label is an :class:`Overlay` (base-frame points, a style, a colour), so the
original plan (:func:`plan_overlays`) and the retarget label sets of ``rrs augment``
(:func:`retarget_overlays`: approach polyline, junction point, reference remainder) are
drawn by the same :func:`draw_overlays`, which projects with the camera calibration of
``meta/rain`` (:func:`dataset_tools.cameras.project`; a wrist camera needs the EE pose).
Images are upscaled by an integer factor first so thin lines stay legible on small frames.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.cameras import project
from rrs.core._optional import require

Color = tuple[int, int, int]
PLAN_COLOR: Color = (0, 220, 255)
GOAL_COLOR: Color = (255, 40, 40)
MASK_COLOR: Color = (255, 0, 255)
APPROACH_COLOR: Color = (255, 200, 0)
JUNCTION_COLOR: Color = (255, 255, 255)
REMAINDER_COLOR: Color = (60, 255, 60)


class Style(enum.Enum):
    """How an overlay's points are drawn."""

    POLYLINE = "polyline"  # connected, with a dot per point
    POINTS = "points"  # dots only
    MARKER = "marker"  # a ringed cross per point (goals, junctions)


@dataclass(frozen=True)
class Overlay:
    """Base-frame points (N, 3) in m, drawn in one style and colour (RGB)."""

    name: str
    points: NDArray[np.float64]
    style: Style
    color: Color


def plan_overlays(plan: NDArray[np.float64], ee_pos: NDArray[np.float64]) -> list[Overlay]:
    """The plan from the EE through its N waypoints (N, 3); the last one marked as the goal."""
    path = np.vstack([np.asarray(ee_pos, float).reshape(1, 3), np.asarray(plan, float)])
    return [
        Overlay("plan", path, Style.POLYLINE, PLAN_COLOR),
        Overlay("interaction point", path[-1:], Style.MARKER, GOAL_COLOR),
    ]


def retarget_overlays(
    approach: NDArray[np.float64], junction: NDArray[np.float64], remainder: NDArray[np.float64]
) -> list[Overlay]:
    """A retarget label set: approach polyline, junction point, reference remainder."""
    return [
        Overlay("approach", np.asarray(approach, float), Style.POLYLINE, APPROACH_COLOR),
        Overlay(
            "reference remainder", np.asarray(remainder, float), Style.POLYLINE, REMAINDER_COLOR
        ),
        Overlay(
            "junction", np.asarray(junction, float).reshape(1, 3), Style.MARKER, JUNCTION_COLOR
        ),
    ]


def upscale(image: NDArray[Any], scale: int) -> NDArray[Any]:
    """Nearest-neighbour upscaling by an integer factor (an image or a mask)."""
    return np.ascontiguousarray(np.repeat(np.repeat(image, scale, axis=0), scale, axis=1))


def tint_mask(
    image: NDArray[np.uint8],
    mask: NDArray[np.bool_],
    color: Color = MASK_COLOR,
    alpha: float = 0.55,
) -> NDArray[np.uint8]:
    """``image`` (H, W, 3) with ``mask`` (H, W) blended towards ``color`` and outlined."""
    cv2 = require("cv2")
    out = image.astype(np.float64)
    out[mask] = (1 - alpha) * out[mask] + alpha * np.asarray(color, float)
    img = np.ascontiguousarray(out.round().astype(np.uint8))
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(img, contours, -1, color, 1)
    return img


def draw_overlays(
    image: NDArray[np.uint8],
    overlays: list[Overlay],
    calib: dict[str, Any],
    ee_pose: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    *,
    scale: int = 1,
) -> NDArray[np.uint8]:
    """Project ``overlays`` into a camera image already upscaled by ``scale``.

    Args:
        image: (H * scale, W * scale, 3) uint8, drawn on in a copy.
        overlays: What to draw.
        calib: The camera's ``meta/rain`` calibration (pixels of the unscaled image).
        ee_pose: EE (position, quaternion xyzw), for cameras mounted on the robot.
        scale: The factor the image was upscaled by.
    """
    cv2 = require("cv2")
    img = np.ascontiguousarray(image.copy())
    r = max(2, scale)
    for ov in overlays:
        uv, front = project(ov.points, calib, ee_pose)
        px = np.round(uv * scale - 0.5).astype(np.int64)  # pixel i spans [i, i + 1)
        pts = [tuple(int(c) for c in p) for p, ok in zip(px, front, strict=True) if ok]
        if ov.style is Style.POLYLINE and len(pts) > 1:
            cv2.polylines(img, [np.array(pts, np.int32)], False, ov.color, 1, cv2.LINE_AA)
        for p in pts:
            if ov.style is Style.MARKER:
                cv2.circle(img, p, 2 * r, ov.color, 1, cv2.LINE_AA)
                cv2.drawMarker(img, p, ov.color, cv2.MARKER_CROSS, 2 * r, 1)
            else:
                cv2.circle(img, p, max(1, r // 2), ov.color, -1, cv2.LINE_AA)
    return img


def caption(image: NDArray[np.uint8], lines: list[str]) -> NDArray[np.uint8]:
    """``image`` with a black band of text lines on top."""
    cv2 = require("cv2")
    h = 14 * len(lines) + 4
    band = np.zeros((h, image.shape[1], 3), np.uint8)
    for i, line in enumerate(lines):
        cv2.putText(
            band,
            line,
            (3, 12 + 14 * i),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.38,
            (255, 255, 255),
            1,
            cv2.LINE_AA,
        )
    return np.vstack([band, image])
