"""Masks in a camera on the hand, propagated from 3-D: project each object, refine by colour.

A colour template from the seed frame cannot follow an object through a wrist camera: the
camera flies from 40 cm above the table to a few cm from the object and turns as it goes.
Where the dataset knows the camera's pose (``meta/rain`` cameras or ``--cameras FILE``: a
mount frame and ``T_mount_cam``) the engine knows more than the image does:

1. every object's 3-D centre per frame (:mod:`annotators.object_motion`: at rest, then with
   the TCP while held, at rest after the release) and its radius;
2. the camera's pose per frame, the EE pose times ``T_mount_cam``.

Each frame, an object's centre is projected; its *region* is the disc of radius
``region_scale`` times its projected radius plus its position error in pixels. Its mask is
the region's pixels whose colour posterior (:class:`~annotators.colour_model.ColourModel`,
learnt from the moving view's seed box, else from the fixed view's mask) is above
``posterior``: visible-only, the fingers and other objects left out.

The confidence of an object's masks is the share of the frames that predict it in view
(centre inside the image, in front of the camera) whose mask has an area within
``[1/area_factor, area_factor]`` of the projected disc's part inside the image.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.colour_model import ColourModel, seed_mask
from annotators.mask_confidence import MaskConfidence
from annotators.object_motion import Anchor, Hold, object_path
from dataset_tools.cameras import pose_matrix
from rrs.core.errors import ConfigError

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class PropagationConfig:
    """How projected objects become masks (module docstring).

    Attributes:
        region_scale: Region radius over the projected object radius.
        posterior: Colour posterior above which a region pixel is the object.
        near_m: Objects closer to the camera than this (along its axis) are not masked.
        area_factor: Plausible mask area range around the projected disc's (confidence).
        shading: Brightness factors the colours are also learnt at (the arm's shadow).
    """

    region_scale: float = 1.5
    posterior: float = 0.5
    near_m: float = 0.02
    area_factor: float = 4.0
    shading: tuple[float, ...] = (1.0, 0.75, 0.5)

    def __post_init__(self) -> None:
        if self.region_scale < 1 or not 0 < self.posterior < 1 or self.area_factor <= 1:
            raise ConfigError(f"invalid PropagationConfig {self}: region_scale >= 1, "
                              "posterior in (0, 1), area_factor > 1")  # fmt: skip


@dataclass(frozen=True)
class PropagatedObject:
    """One object to mask in the moving view: its anchor, holds and colour model."""

    name: str
    anchor: Anchor
    holds: list[Hold]
    colours: ColourModel


@dataclass
class PropagatedEpisode:
    """Per object its masks (T, H, W) bool and their confidence."""

    masks: dict[str, NDArray[np.bool_]] = field(default_factory=dict)
    confidence: dict[str, MaskConfidence] = field(default_factory=dict)


def learn_colours(img: NDArray[np.uint8], fg: NDArray[np.bool_], *,
                  shading: tuple[float, ...]) -> ColourModel:  # fmt: skip
    """The object's colour model from its pixels ``fg`` in ``img``, against the pixels more
    than 2 px away from them."""
    from scipy.ndimage import binary_dilation

    far = ~binary_dilation(fg, iterations=2)
    return ColourModel.learn(img, fg, far, bins=16, shading=shading)


def seed_colours(img: NDArray[np.uint8], box: Box, *, shading: tuple[float, ...]) -> ColourModel:
    """The colour model of the object in ``box`` of a moving view's seed frame."""
    return learn_colours(img, seed_mask(img, box), shading=shading)


def propagate_episode(frames: NDArray[np.uint8], calib: dict[str, Any],
                      ee: NDArray[np.float64], objects: list[PropagatedObject], *,
                      config: PropagationConfig = PropagationConfig(),
                      ) -> PropagatedEpisode:  # fmt: skip
    """Masks of ``objects`` in every frame (T, H, W, 3) of a camera mounted on the TCP.

    Args:
        frames: The moving view's RGB frames.
        calib: Its calibration (:mod:`dataset_tools.cameras`; mount is the TCP frame).
        ee: TCP poses (T, 7): position m and quaternion (x, y, z, w), base frame.
        objects: What to mask.
        config: Region and colour settings.
    """
    t_len, h, w = frames.shape[:3]
    if len(ee) != t_len:
        raise ConfigError(f"{t_len} frames but {len(ee)} EE poses")
    t_cam = np.asarray(calib["T_mount_cam"], dtype=float)
    cams = np.stack([np.linalg.inv(pose_matrix(p[:3], p[3:]) @ t_cam) for p in ee])
    fx, fy, cx, cy = (float(calib[k]) for k in ("fx", "fy", "cx", "cy"))
    yy, xx = np.mgrid[0:h, 0:w] + 0.5  # pixel centres
    out = PropagatedEpisode()
    for obj in objects:
        path = object_path(obj.anchor, obj.holds, ee[:, :3], ee[:, 3:])
        local = np.einsum("tij,tj->ti", cams[:, :3, :3], path) + cams[:, :3, 3]
        masks = np.zeros((t_len, h, w), dtype=bool)
        seen = plausible = empty = wrong = 0
        for t in range(t_len):
            z = local[t, 2]
            if z < config.near_m:
                continue
            u, v = fx * local[t, 0] / z + cx, fy * local[t, 1] / z + cy
            rho = fx * obj.anchor.radius / z
            reach = config.region_scale * rho + fx * obj.anchor.error / z
            d2 = (xx - u) ** 2 + (yy - v) ** 2
            region = d2 <= reach**2
            if not region.any():
                continue
            masks[t] = region & (obj.colours.probability(frames[t]) > config.posterior)
            if 0 <= u < w and 0 <= v < h:
                seen += 1
                expected = max(float((d2 <= rho**2).sum()), 1.0)
                area = float(masks[t].sum())
                empty += area == 0
                ok = 1 / config.area_factor <= area / expected <= config.area_factor
                plausible += ok
                wrong += (not ok) and area > 0
        out.masks[obj.name] = masks
        out.confidence[obj.name] = MaskConfidence(seen, plausible, empty, 0, wrong)
    return out
