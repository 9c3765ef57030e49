"""What a mask tracker is: a box prompt per object, and the two tracker protocols.

:class:`MaskTracker` turns one seed box into a mask per frame; a :class:`MultiObjectTracker`
(SAM 2) follows every object of a clip in one pass. The built-in trackers
(:mod:`annotators.masks_opencv`, :mod:`annotators.masks_sam2`) and any user tracker loaded
by :func:`annotators.masks.load_tracker` implement them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["MaskTracker", "MultiObjectTracker", "ObjectPrompt"]


@dataclass(frozen=True)
class ObjectPrompt:
    """A box prompt for one object.

    Attributes:
        object_id: Instance id (1..255) the masks are returned under.
        frame: Frame (index into the clip) the box is drawn in.
        box: ``(x0, y0, x1, y1)`` pixels, exclusive upper corner.
    """

    object_id: int
    frame: int
    box: tuple[int, int, int, int]


class MaskTracker(Protocol):
    """Turns a seed box into a mask for every frame of a clip.

    A tracker that follows an object in a camera moving with the hand sets the class
    attribute ``follows_moving_camera = True`` (SAM 2 does); annotate leaves such cameras
    RGB only for any other tracker.
    """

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


@runtime_checkable
class MultiObjectTracker(Protocol):
    """A tracker that follows every object of a clip in one pass."""

    def track_objects(
        self, frames: NDArray[np.uint8], prompts: Sequence[ObjectPrompt]
    ) -> dict[int, NDArray[np.bool_]]:
        """Masks (T, H, W) per object id of ``prompts`` (one prompt per id)."""
        ...
