"""A clicked object followed by a box-prompted tracker: SAM 2 with the user's weights.

The click is first a point prompt (:func:`annotators.point_prompt.point_mask`, which
refuses the background); then, in the clicked frame and every later one, the tracker is
prompted with the box around the last mask grown by ``margin`` pixels and its mask is
taken (:class:`annotators.mask_tracker.MaskTracker` on a one-frame clip). With
:class:`annotators.masks_sam2.Sam2Tracker` that is SAM 2's mask of the object; any tracker
of the protocol works (the tests use the OpenCV one). A frame where the tracker finds
nothing keeps the last mask and counts as lost.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from annotators.mask_tracker import MaskTracker
from annotators.point_prompt import PointPrompt, point_mask


def grown_box(mask: NDArray[np.bool_], margin: int) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1), exclusive upper corner, of ``mask`` grown by ``margin`` pixels."""
    h, w = mask.shape
    ys, xs = np.nonzero(mask)
    return (max(int(xs.min()) - margin, 0), max(int(ys.min()) - margin, 0),
            min(int(xs.max()) + 1 + margin, w), min(int(ys.max()) + 1 + margin, h))  # fmt: skip


@dataclass
class BoxFollower:
    """The mask of a clicked object, from a box-prompted tracker.

    Attributes:
        view: The camera clicked.
        tracker: The box-prompted tracker.
        mask: The mask now (H, W).
        margin: Pixels the last mask's box is grown by for the next prompt.
        lost: Frames in a row the tracker found nothing (the last mask is kept).
    """

    view: str
    tracker: MaskTracker
    mask: NDArray[np.bool_]
    margin: int = 2
    lost: int = 0

    @classmethod
    def start(cls, image: NDArray[np.uint8], view: str, click: tuple[int, int],
              tracker: MaskTracker, prompt: PointPrompt | None = None) -> BoxFollower:  # fmt: skip
        """Point-prompt at ``click`` (raises on the background), then ask the tracker."""
        follower = cls(view, tracker, point_mask(image, click, prompt or PointPrompt()))
        follower.update(image)
        return follower

    def update(self, image: NDArray[np.uint8]) -> NDArray[np.bool_]:
        """The tracker's mask in ``image`` for the box around the last mask."""
        box = grown_box(self.mask, self.margin)
        mask = np.asarray(self.tracker.track(image[None], seed_frame=0, box=box)[0], bool)
        if mask.any():
            self.mask, self.lost = mask, 0
        else:
            self.lost += 1
        return self.mask
