"""Target masks for recordings without simulator segmentation: a box in one frame -> all frames.

:class:`OpenCVTracker` segments the object inside the seed box with GrabCut, then follows
it frame to frame in both directions: the previous mask is warped by dense optical flow
(DIS) and refined by GrabCut in a window around it (probable foreground on the warped mask,
probable background in a ``margin`` ring, background beyond), keeping the connected parts
that touch the warped mask. Area guards keep small objects alive: a refinement that shrinks
the mask below ``min_keep`` of the warped one (or of ``min_keep**2`` of the seed) or grows
it beyond ``1 / min_keep`` is rejected for the warped mask, and a dense warp that tears the
mask apart is replaced by a rigid shift by the median flow.

Measured on the demo scene (``tests/annotators/test_masks.py``): mean IoU 0.88 (carried
block) and 0.92 (plate) over a whole episode on 128 px renders. On 64 px AV1 video the small
objects (about 10 px) are often lost, mean target IoU about 0.3: seed and track at higher
resolution, or plug in a stronger tracker.

A tracker is anything with :meth:`MaskTracker.track`. To use SAM 2 instead, write a class
with that method around ``sam2.build_sam.build_sam2_video_predictor`` (``init_state`` on the
frames, ``add_new_points_or_box`` with the seed box, ``propagate_in_video``, threshold the
logits at 0) and pass ``--mask-tracker your_module:YourTracker``; :func:`load_tracker`
imports it. Per-object masks become one lossless instance-id map per frame
(:func:`compose_ids`).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from rrs._optional import require
from rrs.errors import ConfigError


class MaskTracker(Protocol):
    """Turns a seed box into a mask for every frame of a clip."""

    def track(
        self, frames: NDArray[np.uint8], *, seed_frame: int, box: tuple[int, int, int, int]
    ) -> NDArray[np.bool_]:
        """Masks (T, H, W) of the object in ``box`` (x0, y0, x1, y1) of frame ``seed_frame``.

        Args:
            frames: RGB frames (T, H, W, 3) uint8.
            seed_frame: Frame the box is drawn in.
            box: Pixel box, exclusive upper corner.
        """
        ...


@dataclass(frozen=True)
class OpenCVTracker:
    """GrabCut + optical-flow mask propagation.

    Attributes:
        margin: Width (px) of the probable-background ring around the warped mask.
        window: Extra context (px) around the ring that GrabCut sees as background.
        iterations: GrabCut iterations per propagated frame.
        seed_iterations: GrabCut iterations on the seed box.
        min_keep: A refined mask whose area is below ``min_keep`` times (or above its inverse
            times) the motion-propagated one is rejected for the propagated one.
        seed: Seed of OpenCV's RNG, set before every GrabCut call (its k-means
            initialisation is random), so the same frames give the same masks.
    """

    margin: int = 4
    window: int = 8
    iterations: int = 2
    seed_iterations: int = 5
    min_keep: float = 0.5
    seed: int = 0

    def __post_init__(self) -> None:
        if min(self.margin, self.window, self.iterations, self.seed_iterations) < 1:
            raise ConfigError(f"invalid OpenCV tracker settings {self}: sizes must be >= 1")
        if not 0 < self.min_keep <= 1:
            raise ConfigError(f"min_keep={self.min_keep}: must be in (0, 1]")

    def track(
        self, frames: NDArray[np.uint8], *, seed_frame: int, box: tuple[int, int, int, int]
    ) -> NDArray[np.bool_]:
        """See :meth:`MaskTracker.track`."""
        cv2 = require("cv2")
        frames = np.ascontiguousarray(frames)
        gray = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in frames]
        out = np.zeros(frames.shape[:3], dtype=bool)
        out[seed_frame] = self._seed(cv2, frames[seed_frame], box)
        flow = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
        for order in (range(seed_frame + 1, len(frames)), range(seed_frame - 1, -1, -1)):
            for t in order:
                prev = t - 1 if t > seed_frame else t + 1
                warped = self._warp(cv2, flow, gray[prev], gray[t], out[prev])
                out[t] = self._refine(cv2, frames[t], warped, int(out[seed_frame].sum()))
        return out

    def _seed(self, cv2: Any, img: NDArray[np.uint8], box: tuple[int, int, int, int]) -> Any:
        h, w = img.shape[:2]
        x0, y0, x1, y1 = (
            max(box[0] - 1, 0),
            max(box[1] - 1, 0),
            min(box[2] + 1, w),
            min(box[3] + 1, h),
        )
        gc = np.zeros((h, w), np.uint8)
        bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
        cv2.setRNGSeed(self.seed)  # GrabCut's k-means draws from OpenCV's global RNG
        cv2.grabCut(
            img,
            gc,
            (x0, y0, x1 - x0, y1 - y0),
            bgd,
            fgd,
            self.seed_iterations,
            cv2.GC_INIT_WITH_RECT,
        )
        mask = (gc == cv2.GC_FGD) | (gc == cv2.GC_PR_FGD)
        inside = np.zeros_like(mask)
        inside[box[1] : box[3], box[0] : box[2]] = True
        mask &= inside
        if mask.sum() < self.min_keep * inside.sum():  # lost in a tiny box: the box itself
            return inside
        return mask

    def _warp(self, cv2: Any, flow: Any, g_prev: Any, g_now: Any, mask: Any) -> Any:
        back = flow.calc(g_now, g_prev, None)  # where each pixel of g_now was in g_prev
        h, w = mask.shape
        yy, xx = np.mgrid[:h, :w].astype(np.float32)
        m8 = mask.astype(np.uint8)
        warped = cv2.remap(m8, xx + back[..., 0], yy + back[..., 1], cv2.INTER_NEAREST) > 0
        if warped.sum() >= self.min_keep * mask.sum():
            return warped
        # the dense warp tore the mask apart (small objects): move it rigidly instead
        dx, dy = -np.median(back[warped | mask], axis=0)
        shift = np.array([[1.0, 0.0, dx], [0.0, 1.0, dy]], dtype=np.float32)
        moved = cv2.warpAffine(m8, shift, (w, h), flags=cv2.INTER_NEAREST) > 0
        return moved if moved.any() else mask

    def _refine(self, cv2: Any, img: NDArray[np.uint8], warped: Any, seed_area: int) -> Any:
        if not warped.any():
            return warped
        k = np.ones((3, 3), np.uint8)
        w8 = warped.astype(np.uint8)
        ring = cv2.dilate(w8, k, iterations=self.margin) > 0
        ys, xs = np.nonzero(ring)
        pad = self.window
        y0, y1 = max(ys.min() - pad, 0), min(ys.max() + pad + 1, img.shape[0])
        x0, x1 = max(xs.min() - pad, 0), min(xs.max() + pad + 1, img.shape[1])
        gc = np.full((y1 - y0, x1 - x0), cv2.GC_BGD, np.uint8)
        gc[ring[y0:y1, x0:x1]] = cv2.GC_PR_BGD
        near = cv2.dilate(w8, k, iterations=1)[y0:y1, x0:x1] > 0
        gc[near] = cv2.GC_PR_FGD
        bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
        cv2.setRNGSeed(self.seed)
        try:
            cv2.grabCut(
                np.ascontiguousarray(img[y0:y1, x0:x1]),
                gc,
                None,
                bgd,
                fgd,
                self.iterations,
                cv2.GC_INIT_WITH_MASK,
            )
        except cv2.error:  # degenerate window (one colour): keep the warped mask
            return warped
        fg = ((gc == cv2.GC_FGD) | (gc == cv2.GC_PR_FGD)).astype(np.uint8)
        n, lab = cv2.connectedComponents(fg)
        touching = np.unique(lab[near & (fg > 0)])
        keep = np.isin(lab, touching[touching > 0])
        area, prior = int(keep.sum()), int(warped.sum())
        low = max(self.min_keep * prior, self.min_keep**2 * seed_area)
        if not low <= area <= prior / self.min_keep:
            return warped  # refinement lost or leaked the object: trust the motion
        out = np.zeros_like(warped)
        out[y0:y1, x0:x1] = keep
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
    stack = np.stack([masks[i] for i in ids])  # (K, T, H, W)
    area = stack.sum(axis=(2, 3)).astype(np.float64)  # (K, T)
    cost = np.where(stack, area[:, :, None, None], np.inf)
    best = np.argmin(cost, axis=0)
    any_fg = stack.any(axis=0)
    return np.where(any_fg, np.asarray(ids, dtype=np.uint8)[best], 0).astype(np.uint8)


def load_tracker(spec: str) -> MaskTracker:
    """``"opencv"`` or ``"module:attr"`` (a tracker class or factory called with no arguments)."""
    if spec == "opencv":
        return OpenCVTracker()
    module, _, attr = spec.partition(":")
    if not module or not attr:
        raise ConfigError(f"mask tracker {spec!r}: use 'opencv' or 'module:attr'")
    try:
        factory = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"mask tracker {spec!r} cannot be loaded: {exc}") from exc
    tracker = factory()
    if not callable(getattr(tracker, "track", None)):
        raise ConfigError(f"mask tracker {spec!r} has no track(frames, seed_frame=, box=) method")
    return tracker
