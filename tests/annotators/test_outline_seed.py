"""Seeding an object by its outline when its colours are those around it (a drawer)."""

from __future__ import annotations

import numpy as np

from annotators.colour_model import seed_mask
from annotators.masks_opencv import OpenCVTracker
from annotators.outline_seed import barrier, outline_mask

TAN, RIM = (150, 120, 90), (110, 80, 50)


def _scene() -> tuple[np.ndarray, np.ndarray, tuple[int, int, int, int]]:
    """A 40 x 40 tan image; a tan 'drawer' drawn only by its darker rim, in a box that also
    holds a strip of the tan surround (right) and of a darker 'cabinet' (bottom)."""
    img = np.full((40, 40, 3), TAN, np.uint8)
    img[26:, 8:24] = (90, 70, 50)  # the cabinet, below the drawer and beyond the box
    obj = np.zeros((40, 40), bool)
    obj[10:24, 8:20] = True
    img[obj] = RIM
    img[11:23, 9:19] = TAN  # inside the rim: the drawer's floor, the table's colour
    return img, obj, (8, 10, 24, 30)  # x0 y0 x1 y1: 4 px of table right, 4 of cabinet below


def test_barrier_is_the_largest_step_of_the_easiest_path() -> None:
    img = np.zeros((1, 5, 3), np.uint8)
    img[0, :, 0] = [0, 10, 40, 45, 0]
    ring = np.array([[True, False, False, False, False]])
    # steps 10, 30, 5, 45 from the left: the barrier is the largest step so far
    np.testing.assert_array_equal(barrier(img, ring)[0], [0, 10, 30, 30, 45])


def test_outline_finds_an_object_of_the_surround_colour() -> None:
    img, obj, box = _scene()
    by_colour = seed_mask(img, box)
    assert by_colour.sum() == 16 * 20  # colour cannot tell it apart: the whole box
    got = outline_mask(img, box)
    assert got is not None
    iou = (got & obj).sum() / (got | obj).sum()
    assert iou >= 0.95, iou


def test_outline_of_a_box_covering_the_image_is_none() -> None:
    img, _, _ = _scene()
    assert outline_mask(img, (0, 0, 40, 40)) is None


def test_tracker_seeds_a_weak_object_by_its_outline() -> None:
    img, obj, box = _scene()
    frames = np.repeat(img[None], 3, axis=0)
    masks = OpenCVTracker().track(frames, seed_frame=0, box=box)
    for m in masks:
        assert (m & obj).sum() / (m | obj).sum() >= 0.9
