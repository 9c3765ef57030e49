"""The built-in mask tracker: a colour model and a shape template searched frame to frame.

From the seed box, :func:`~annotators.colour_model.seed_mask` finds the object's pixels and
a :class:`~annotators.colour_model.ColourModel` learns their colour against the rest of the
seed frame. The object is then a binary *template* (its shape) at a pixel *position*. In
each frame, in both directions from the seed:

1. the colour posterior ``p`` of the frame is turned into a score ``2 p - 1`` per pixel;
2. the template is matched (``cv2.matchTemplate``, sum of scores under the template) in a
   window around the predicted position (last position plus a damped velocity, so an object
   carried by the gripper is followed), of radius ``search`` times the image size;
3. the object is *found* when at least ``min_found`` of the template's pixels (and 2 px)
   match its colour at the best position; its visible mask is then the template, grown by
   one pixel, intersected with ``p > threshold`` (gripper fingers, the arm and objects in
   front are left out), and refined by GrabCut for small objects; the template itself is
   the seed's shape throughout;
4. otherwise the object is *lost* (hidden or out of view): its mask is what matches its
   colour at the predicted position (usually nothing), and the search window doubles each
   frame until it covers the image, so the object is picked up again wherever it reappears
   (re-seeding on loss); where it was last seen whole is tried in every frame too, so an
   object the arm hid comes back there rather than on a look-alike met meanwhile.

An object whose colours are those around it (a drawer of the cabinet's wood on a table of
the same tan) is seeded by its outline instead (:mod:`annotators.outline_seed`) and held
where it is, only pixels clearly of something else (the arm) cut out.

Measured by ``benchmarks/bench_masks.py`` on the demo scene against the simulator's
segmentation (pooled mean IoU of visible-only masks, boxes at frame 0 only).
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from annotators.colour_model import ColourModel, colour_cells, seed_mask
from annotators.grabcut_refine import refine_grabcut
from annotators.mask_tracker import ObjectPrompt
from annotators.outline_seed import outline_mask
from rrs.core._optional import require
from rrs.core.errors import ConfigError


@dataclass
class _Shape:
    """The object's fixed template: the mask (h, w), as float32 for matching, its area (px)
    and the mask grown by one pixel, padded to (h + 2, w + 2)."""

    mask: NDArray[np.bool_]
    as_float: NDArray[np.float32]
    area: int
    grown: NDArray[np.bool_]

    @classmethod
    def of(cls, cv2: Any, template: NDArray[np.float32]) -> _Shape:
        mask = template > 0.5
        grow = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
        padded = np.zeros((grow.shape[0] + 2, grow.shape[1] + 2), bool)
        padded[1:-1, 1:-1] = grow
        return cls(mask, mask.astype(np.float32), int(mask.sum()), padded)


@dataclass
class _State:
    """Where the object is: template, top-left (y, x) px, velocity (px/frame), the colour
    posterior above which a pixel of the template is visible, and the top-left where it
    was last seen whole (``anchor``)."""

    shape: _Shape
    pos: NDArray[np.float64]
    vel: NDArray[np.float64]
    threshold: float
    weak: bool = False
    lost: int = 0
    anchor: NDArray[np.float64] | None = None


def _crop(mask: NDArray[np.bool_]) -> tuple[NDArray[np.float32], NDArray[np.float64]]:
    ys, xs = np.nonzero(mask)
    y0, x0 = ys.min(), xs.min()
    return mask[y0 : ys.max() + 1, x0 : xs.max() + 1].astype(np.float32), np.array(
        [y0, x0], dtype=np.float64
    )


def _window(values: NDArray[np.float32], y0: int, x0: int, h: int, w: int,
            fill: float) -> NDArray[np.float32]:  # fmt: skip
    """``values[y0:y0 + h, x0:x0 + w]`` with ``fill`` where it leaves the image."""
    out = np.full((h, w), fill, values.dtype)
    ys = slice(max(y0, 0), min(y0 + h, values.shape[0]))
    xs = slice(max(x0, 0), min(x0 + w, values.shape[1]))
    if ys.start < ys.stop and xs.start < xs.stop:
        out[ys.start - y0 : ys.stop - y0, xs.start - x0 : xs.stop - x0] = values[ys, xs]
    return out


class _Cells:
    """The colour histogram cell of every pixel of a clip (T, H, W), computed a block of
    frames at a time when first asked for and kept: the objects of one clip share it."""

    def __init__(self, frames: NDArray[np.uint8], bins: int, block: int = 64) -> None:
        self.frames, self.bins, self.block = frames, bins, block
        self._blocks: dict[int, NDArray[np.uint16]] = {}

    def block_of(self, t: int) -> tuple[int, NDArray[np.uint16]]:
        start = t - t % self.block
        if start not in self._blocks:
            self._blocks[start] = colour_cells(self.frames[start : start + self.block], self.bins)
        return start, self._blocks[start]


class _Posteriors:
    """The colour model's posterior of frame t (H, W), looked up a block of frames at a time
    (one NumPy pass per block instead of one per frame)."""

    def __init__(self, model: ColourModel, cells: _Cells) -> None:
        self.model, self.cells = model, cells
        self._start = -1
        self._probs: NDArray[np.float32] = np.zeros(0, np.float32)

    def __getitem__(self, t: int) -> NDArray[np.float32]:
        start, block = self.cells.block_of(t)
        if start != self._start:
            self._start, self._probs = start, self.model.of_cells(block)
        return self._probs[t - start]


def _count(mask: NDArray[np.bool_], tmpl: NDArray[np.bool_], y: int, x: int) -> int:
    """Pixels of ``mask`` (H, W) under ``tmpl`` placed with its top-left at (y, x):
    ``(_paste(mask.shape, tmpl, y, x) & mask).sum()`` without the full-frame masks."""
    (h, w), (rows, cols) = tmpl.shape, mask.shape
    ys, xs = slice(max(y, 0), min(y + h, rows)), slice(max(x, 0), min(x + w, cols))
    if ys.start >= ys.stop or xs.start >= xs.stop:
        return 0
    inner = tmpl[ys.start - y : ys.stop - y, xs.start - x : xs.stop - x]
    return int(np.count_nonzero(inner & mask[ys, xs]))


def _paste(shape: tuple[int, int], tmpl: NDArray[np.bool_], y: int, x: int) -> NDArray[np.bool_]:
    """``tmpl`` placed with its top-left at (y, x) in an empty (H, W) mask (clipped)."""
    out = np.zeros(shape, bool)
    h, w = tmpl.shape
    ys, xs = slice(max(y, 0), min(y + h, shape[0])), slice(max(x, 0), min(x + w, shape[1]))
    if ys.start < ys.stop and xs.start < xs.stop:
        out[ys, xs] = tmpl[ys.start - y : ys.stop - y, xs.start - x : xs.stop - x]
    return out


@functools.lru_cache(maxsize=32)
def _displacement(radius: int) -> NDArray[np.float32]:
    """Squared displacement (2r + 1, 2r + 1) from the centre of a search window, in radii
    (read-only: the search subtracts a multiple of it)."""
    d = np.arange(-radius, radius + 1, dtype=np.float32) / radius
    out = (d[:, None] ** 2 + d[None, :] ** 2).astype(np.float32, copy=False)
    out.flags.writeable = False
    return out


@contextmanager
def _one_thread(cv2: Any) -> Iterator[None]:
    """OpenCV's thread pool off for the block, then as it was. On frames of a few dozen to a
    few hundred pixels its parallel loops cost more CPU than they save (the SO-101 recording
    at 64 px: 25.0 -> 18.6 s of CPU, most of it system time; the same masks)."""
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(threads)


@dataclass(frozen=True)
class OpenCVTracker:
    """Colour-template mask tracker (see the module docstring). Settings only, so it can be
    sent to worker processes (``runs_in_workers``: annotate's ``--workers`` track episodes
    in parallel).

    Attributes:
        search: Search radius per frame, as a fraction of the larger image side (>= 3 px).
        min_found: Fraction of the template's pixels that must match its colour to count
            the object as found.
        confident: Fraction of the template's pixels matching its colour at which the object
            counts as seen whole; the position where it was last seen whole is tried again
            in every later frame and taken when the object is whole there again and
            matches better than the best match of the search (an object hidden by the
            arm reappears where it was, not on a look-alike the widening search met).
        stay: Score penalty, in template areas, of a displacement of one search radius
            from the predicted position (quadratic): still objects stay put when an
            object of their colour passes by.
        damping: Weight of the last displacement in the velocity estimate.
        threshold: Colour posterior above which a template pixel is visible.
        weak_threshold: The same for an object whose colour does not stand out in its box
            (the seed fell back to the box, e.g. a drawer of the cabinet's wood): only
            pixels clearly of something else (the arm) are cut out.
        grow_below: Templates smaller than this (px) are grown by one pixel before the
            visible pixels are cut from them.
        grabcut: GrabCut iterations refining small objects' masks (0: none).
        grabcut_below: Template area (px) below which GrabCut refines (a few dozen pixels:
            the border is most of the mask).
        outline_above: Box area (px) from which an object whose colours do not stand out
            is seeded by its outline (:func:`~annotators.outline_seed.outline_mask`);
            in a smaller box the edges are blurred over most of it, and the box is kept.
        small: Objects whose seed mask covers less than this fraction of the image (a
            cube, not a plate) learn their colours as seen; larger ones also in shadow.
        shading: Brightness factors a large object's colours are also learnt at.
        bins: Colour histogram cells per axis.
    """

    search: float = 0.08
    min_found: float = 0.2
    confident: float = 0.9
    stay: float = 0.5
    damping: float = 0.5
    threshold: float = 0.25
    weak_threshold: float = 0.05
    grow_below: int = 10**9
    grabcut: int = 1
    grabcut_below: int = 100
    outline_above: int = 100
    small: float = 0.005
    shading: tuple[float, ...] = (1.0, 0.75, 0.5)
    bins: int = 16
    runs_in_workers: ClassVar[bool] = True

    def __post_init__(self) -> None:
        if not 0 < self.search <= 1 or not 0 < self.min_found <= 1:
            raise ConfigError(f"invalid OpenCV tracker settings {self}: search, min_found (0, 1]")
        if not 0 <= self.damping <= 1 or self.bins < 2 or min(self.stay, self.grabcut) < 0:
            raise ConfigError(f"invalid OpenCV tracker settings {self}")
        if not 0 <= self.weak_threshold <= self.threshold < 1:
            raise ConfigError(f"invalid OpenCV tracker settings {self}: thresholds")

    def track(
        self, frames: NDArray[np.uint8], *, seed_frame: int, box: tuple[int, int, int, int]
    ) -> NDArray[np.bool_]:
        """Masks (T, H, W) of the object in ``box`` (x0, y0, x1, y1) of frame ``seed_frame``.

        Args:
            frames: RGB frames (T, H, W, 3) uint8.
            seed_frame: Frame the box is drawn in.
            box: Pixel box, exclusive upper corner.
        """
        return self.track_objects(frames, [ObjectPrompt(1, seed_frame, box)])[1]

    def track_objects(self, frames: NDArray[np.uint8],
                      prompts: Sequence[ObjectPrompt]) -> dict[int, NDArray[np.bool_]]:  # fmt: skip
        """Masks (T, H, W) per object id of ``prompts`` (one prompt per id), each tracked as
        :meth:`track` tracks it; the objects share the clip's colour cells."""
        cv2 = require("cv2")
        frames = np.ascontiguousarray(frames)
        cells = _Cells(frames, self.bins)
        with _one_thread(cv2):
            return {p.object_id: self._track(cv2, frames, cells, p.frame, p.box) for p in prompts}

    def _track(self, cv2: Any, frames: NDArray[np.uint8], cells: _Cells, seed_frame: int,
               box: tuple[int, int, int, int]) -> NDArray[np.bool_]:  # fmt: skip
        seed = seed_mask(frames[seed_frame], box)
        weak = int(seed.sum()) == (box[2] - box[0]) * (box[3] - box[1])
        if weak and seed.sum() >= self.outline_above:  # colours of the surround: outline
            outline = outline_mask(frames[seed_frame], box)
            seed = seed if outline is None else outline
        grown = cv2.dilate(seed.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        small = seed.sum() < self.small * seed.size
        model = ColourModel.learn(frames[seed_frame], seed, ~grown, bins=self.bins,
                                  shading=(1.0,) if small else self.shading)  # fmt: skip
        out = np.zeros(frames.shape[:3], dtype=bool)
        out[seed_frame] = seed
        thr = self.weak_threshold if weak else self.threshold
        probs = _Posteriors(model, cells)
        for order in (range(seed_frame + 1, len(frames)), range(seed_frame - 1, -1, -1)):
            tmpl, pos = _crop(seed)
            state = _State(_Shape.of(cv2, tmpl), pos, np.zeros(2), thr, weak)
            for t in order:
                out[t] = self._step(cv2, frames[t], probs[t], state)
        return out

    def _locate(self, cv2: Any, prob: NDArray[np.float32], st: _State) -> tuple[int, int]:
        """Best top-left (y, x) of the template near its predicted position."""
        h, w = prob.shape
        tmpl = st.shape.mask
        th, tw = tmpl.shape
        base = max(3, int(round(self.search * max(h, w))))
        radius = min(base * 2**st.lost, max(h, w))
        pred = st.pos + st.vel
        py = int(round(min(max(float(pred[0]), 1 - th), h - 1)))
        px = int(round(min(max(float(pred[1]), 1 - tw), w - 1)))
        # the posterior as a score in [-1, 1], -1 off the image, around the prediction
        win = 2.0 * _window(prob, py - radius, px - radius, th + 2 * radius, tw + 2 * radius,
                            0.0) - 1.0  # fmt: skip
        res = cv2.matchTemplate(win, st.shape.as_float, cv2.TM_CCORR)
        if self.stay > 0:  # prefer small displacements from the prediction
            res = res - self.stay * float(st.shape.area) * _displacement(radius)
        iy, ix = np.unravel_index(int(np.argmax(res)), res.shape)
        return py - radius + int(iy), px - radius + int(ix)

    def _step(
        self, cv2: Any, img: NDArray[np.uint8], prob: NDArray[np.float32], st: _State
    ) -> NDArray[np.bool_]:
        """The visible mask (H, W) in one frame; updates ``st``."""
        h, w = prob.shape
        shape = (h, w)
        tmpl = st.shape.mask
        colour = prob > 0.5
        if st.weak:  # no colour to search with (a drawer of the cabinet's wood): stay put
            here = _paste(shape, tmpl, int(round(st.pos[0])), int(round(st.pos[1])))
            return here & (prob > st.threshold)
        by, bx = self._locate(cv2, prob, st)
        area = st.shape.area
        seen = _count(colour, tmpl, by, bx)
        if st.anchor is not None:  # hidden objects come back where they were last seen whole
            ay, ax = int(st.anchor[0]), int(st.anchor[1])
            there = _count(colour, tmpl, ay, ax)
            if there > seen and there >= self.confident * area:
                by, bx, seen = ay, ax, there
        if seen >= self.confident * area:
            st.anchor = np.array([by, bx], dtype=np.float64)
        if seen < max(2.0, self.min_found * area):
            st.lost += 1  # hidden or gone: look wider next frame
            st.vel = np.zeros(2)
            return _paste(shape, tmpl, int(round(st.pos[0])), int(round(st.pos[1]))) & colour
        new = np.array([by, bx], dtype=np.float64)
        st.vel = self.damping * (new - st.pos) + (1.0 - self.damping) * st.vel
        st.pos, st.lost = new, 0
        if area < self.grow_below:
            region = _paste(shape, st.shape.grown, by - 1, bx - 1)
        else:
            region = _paste(shape, tmpl, by, bx)
        visible = region & (prob > st.threshold)
        if self.grabcut and area < self.grabcut_below and np.count_nonzero(visible) >= 4:
            visible = refine_grabcut(cv2, img, visible, prob, iterations=self.grabcut)
        return visible
