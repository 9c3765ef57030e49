"""The Act page's overlays: plan points projected where the camera sees them, the mask tinted."""

from __future__ import annotations

import numpy as np
from dashboard_helpers import down_camera

from annotators.drawing import GOAL_COLOR
from dataset_tools.cameras import project
from examples.mask_servo import mask_point
from rrs.dashboard.overlay import ALPHA, DISPLAY, TINT, compose, jpeg


def test_projection_inverts_the_pixel_ray() -> None:
    cal = down_camera()
    mask = np.zeros((64, 64), bool)
    mask[40:44, 10:14] = True
    point = mask_point(mask, cal, plane_z=0.2)
    (uv,), (front,) = project(point[None], cal)
    assert tuple(uv) == (12.0, 42.0) and front  # the mask's centroid (pixel centres at +0.5)
    _, behind = project(np.array([[0.5, 0.0, 2.0]]), cal)  # above the camera
    assert not behind.any()


def test_compose_enlarges_tints_the_mask_and_draws_the_plan() -> None:
    rgb = np.full((64, 64, 3), 100, np.uint8)
    mask = np.zeros((64, 64), bool)
    mask[10:20, 10:20] = True
    cal = down_camera()
    plan = np.array([[0.5, 0.0, 0.2], [0.5 - 20 * 0.8 / 64, -10 * 0.8 / 64, 0.2]])
    out = compose(rgb, mask, plan, cal)
    s = DISPLAY // 64
    assert out.shape == (64 * s, 64 * s, 3)
    inside = out[15 * s, 15 * s].astype(float)
    assert np.allclose(inside, (1 - ALPHA) * 100 + ALPHA * np.array(TINT), atol=1)
    np.testing.assert_array_equal(out[10 * s, 15 * s], TINT)  # the outline
    assert (out[5 * s, 50 * s] == 100).all()  # untouched
    end = out[round(42.0 * s - 0.5), round(12.0 * s - 0.5)]  # the plan's end: its marker
    assert tuple(end) == GOAL_COLOR
    assert jpeg(out)[:2] == b"\xff\xd8"
