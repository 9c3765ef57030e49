"""The OpenCV point prompt on drawn images: the clicked object's region, background refused."""

from __future__ import annotations

import numpy as np
import pytest

from annotators.point_prompt import PointFollower, PromptError, centroid, point_mask

TABLE = (196, 170, 130)  # tan


def scene(red_at: tuple[int, int] = (20, 30)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 64x64 table with a two-tone red cube (lit top, shaded side) and a blue block."""
    img = np.zeros((64, 64, 3), np.uint8)
    img[:] = TABLE
    red = np.zeros((64, 64), bool)
    y, x = red_at
    red[y : y + 6, x : x + 8] = True
    img[y : y + 3, x : x + 8] = (240, 42, 34)  # lit
    img[y + 3 : y + 6, x : x + 8] = (120, 20, 16)  # shaded: same hue, half the value
    blue = np.zeros((64, 64), bool)
    blue[40:48, 44:50] = True
    img[blue] = (40, 70, 210)
    return img, red, blue


def test_a_click_on_an_object_gives_its_region_lit_and_shaded() -> None:
    img, red, blue = scene()
    mask = point_mask(img, (33, 21))  # (x, y) on the lit face
    assert mask.sum() == red.sum() == 48
    np.testing.assert_array_equal(mask, red)
    np.testing.assert_array_equal(point_mask(img, (33, 24)), red)  # on the shaded face
    np.testing.assert_array_equal(point_mask(img, (46, 44)), blue)


@pytest.mark.parametrize("click", [(2, 2), (60, 30), (32, 12)])
def test_a_click_on_the_background_is_refused(click: tuple[int, int]) -> None:
    img, _, _ = scene()
    with pytest.raises(PromptError, match="background"):
        point_mask(img, click)


def test_a_click_outside_the_image_is_refused() -> None:
    img, _, _ = scene()
    with pytest.raises(PromptError, match="outside the 64x64 image"):
        point_mask(img, (64, 3))


def test_the_follower_keeps_the_clicked_object_when_it_moves() -> None:
    img, red, _ = scene()
    f = PointFollower.start(img, "agentview", centroid(red))
    for dx in (2, 4, 6, 8):  # pushed right 2 px a frame
        moved, red_now, _ = scene((20, 30 + dx))
        np.testing.assert_array_equal(f.update(moved), red_now)
    assert f.lost == 0
    hidden = scene()[0]
    hidden[:] = TABLE  # the object is gone: the last mask is kept, counted as lost
    np.testing.assert_array_equal(f.update(hidden), red_now)
    assert f.lost == 1


def test_a_box_prompted_tracker_refines_and_follows_the_click() -> None:
    from annotators.box_follower import BoxFollower, grown_box
    from annotators.masks_opencv import OpenCVTracker

    img, red, blue = scene()
    assert grown_box(red, 2) == (28, 18, 40, 28)
    f = BoxFollower.start(img, "agentview", (33, 21), OpenCVTracker())
    assert (f.mask & red).sum() >= 0.8 * red.sum() and not (f.mask & blue).any()
    moved, red_now, _ = scene((21, 31))
    m = f.update(moved)
    assert (m & red_now).sum() >= 0.8 * red_now.sum() and f.lost == 0
    with pytest.raises(PromptError, match="background"):
        BoxFollower.start(img, "agentview", (2, 2), OpenCVTracker())
