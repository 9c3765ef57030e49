"""A point prompt: the mask of the object under a click, with OpenCV.

The object is the 4-connected region around the clicked pixel of its colour: of its
hue (within ``hue``, at least half its saturation) when it is a colour, so the lit and the
shaded faces of a red cube are one region; else within ``chroma`` on Lab's a* and b* and
``lightness`` on L*; a small gap is closed (morphological closing). A click on the background (the
table, the floor of the image) fills a large region: more than ``max_fraction`` of the
image, or touching two sides of it, and raises :class:`PromptError`, a message the
dashboard shows.

:class:`PointFollower` keeps the mask of a clicked object in later frames of a camera that
does not move with the arm: it prompts again at the centroid of the last mask (or at the
first click while the arm hides the object), which follows an object that is pushed or
carried while its colour region stays whole.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require
from rrs.core.errors import RainError


class PromptError(RainError):
    """The click does not pick out an object (background, outside the image)."""


@dataclass(frozen=True)
class PointPrompt:
    """Settings of :func:`point_mask`.

    Attributes:
        hue: Largest hue difference (OpenCV's 0..180 scale) in a coloured object.
        saturated: Saturation (0..255) from which the clicked colour counts as a colour.
        chroma: Largest difference of a* and b* from the clicked colour (8-bit Lab units).
        lightness: Largest difference of L* from the clicked colour (shading).
        max_fraction: Largest share of the image an object may cover.
        min_pixels: Smallest object, pixels.
    """

    hue: int = 10
    saturated: int = 90
    chroma: int = 12
    lightness: int = 60
    max_fraction: float = 0.12
    min_pixels: int = 4


def point_mask(image: NDArray[np.uint8], point: tuple[int, int],
               prompt: PointPrompt = PointPrompt()) -> NDArray[np.bool_]:  # fmt: skip
    """Mask (H, W) of the object at ``point`` = (x, y) pixels in ``image`` (H, W, 3) RGB."""
    cv2 = require("cv2")
    h, w = image.shape[:2]
    x, y = int(point[0]), int(point[1])
    if not (0 <= x < w and 0 <= y < h):
        raise PromptError(f"the click ({x}, {y}) is outside the {w}x{h} image")
    image = np.ascontiguousarray(image)
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV).astype(np.int16)
    seed = np.median(hsv[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2].reshape(-1, 3), axis=0)
    if seed[1] >= prompt.saturated:  # a coloured object: its hue, whatever the shading
        dh = np.abs(hsv[..., 0] - seed[0])
        near = (np.minimum(dh, 180 - dh) <= prompt.hue) & (hsv[..., 1] >= seed[1] / 2)
        near &= hsv[..., 2] >= 20
        near[y, x] = True
        _, labels = cv2.connectedComponents(near.astype(np.uint8), connectivity=4)
        mask = labels == labels[y, x]
    else:  # grey, white, wood: colours near the clicked one in Lab
        lab = cv2.cvtColor(image, cv2.COLOR_RGB2LAB)
        flood = np.zeros((h + 2, w + 2), np.uint8)
        tol = (prompt.lightness, prompt.chroma, prompt.chroma)
        flags = 4 | cv2.FLOODFILL_MASK_ONLY | cv2.FLOODFILL_FIXED_RANGE | (1 << 8)
        cv2.floodFill(lab, flood, (x, y), (0, 0, 0), tol, tol, flags)
        mask = flood[1:-1, 1:-1] > 0
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)) > 0
    share = float(mask.mean())
    sides = sum(int(edge.any()) for edge in (mask[0], mask[-1], mask[:, 0], mask[:, -1]))
    if share > prompt.max_fraction or sides >= 2:
        raise PromptError(f"the click ({x}, {y}) is on the background (a region of "
                          f"{100 * share:.0f} % of the image); click on an object")  # fmt: skip
    if mask.sum() < prompt.min_pixels:
        raise PromptError(f"the click ({x}, {y}) picks out only {int(mask.sum())} pixels; "
                          "click nearer an object's middle")  # fmt: skip
    return mask


def centroid(mask: NDArray[np.bool_]) -> tuple[int, int]:
    """(x, y) pixel of the mask pixel nearest the mask's centroid (inside the mask)."""
    ys, xs = np.nonzero(mask)
    cx, cy = xs.mean(), ys.mean()
    k = int(np.argmin((xs - cx) ** 2 + (ys - cy) ** 2))
    return int(xs[k]), int(ys[k])


@dataclass
class PointFollower:
    """The mask of a clicked object in later frames of a static camera.

    Attributes:
        view: The camera clicked.
        click: The clicked pixel (x, y).
        mask: The mask now (H, W).
        prompt: Point-prompt settings.
        lost: Frames in a row the object was not found (the last mask is kept).
    """

    view: str
    click: tuple[int, int]
    mask: NDArray[np.bool_]
    prompt: PointPrompt = field(default_factory=PointPrompt)
    lost: int = 0

    @classmethod
    def start(cls, image: NDArray[np.uint8], view: str, click: tuple[int, int],
              prompt: PointPrompt = PointPrompt()) -> PointFollower:  # fmt: skip
        """Prompt at ``click``; raises :class:`PromptError` on the background."""
        return cls(view, (int(click[0]), int(click[1])), point_mask(image, click, prompt), prompt)

    def update(self, image: NDArray[np.uint8]) -> NDArray[np.bool_]:
        """The mask in ``image``: prompted at the last centroid, else at the click."""
        area = int(self.mask.sum())
        for point in (centroid(self.mask), self.click):
            try:
                mask = point_mask(image, point, self.prompt)
            except PromptError:
                continue
            if area / 4 <= mask.sum() <= area * 4:  # the same object, not a neighbour
                self.mask, self.lost = mask, 0
                return mask
        self.lost += 1
        return self.mask
