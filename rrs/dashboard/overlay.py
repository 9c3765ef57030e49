"""What a dashboard page shows of one camera: the image, the target mask tinted, the plan.

The image is enlarged (nearest pixel) to about :data:`DISPLAY` pixels, the target mask
tinted over it with its outline, and the plan's waypoints (base frame, m) drawn where a
camera fixed to the base sees them (its calibration, :mod:`examples.cameras`); cameras
on the arm show the mask only. The drawing is ``rrs inspect``'s
(:mod:`annotators.drawing`: the same colours, projection and marker of the plan's end).
Frames go to the page as JPEG.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.drawing import (
    GOAL_COLOR,
    PLAN_COLOR,
    Overlay,
    Style,
    draw_overlays,
    tint_mask,
    upscale,
)
from rrs.core._optional import require

DISPLAY = 288  # px, the enlarged image's side
TINT = (255, 0, 200)  # magenta
ALPHA = 0.45


def compose(rgb: NDArray[np.uint8], mask: NDArray[Any] | None,
            plan: NDArray[np.float64] | None = None,
            calib: Mapping[str, Any] | None = None) -> NDArray[np.uint8]:  # fmt: skip
    """The enlarged image (S, S, 3) with the mask tinted and the plan drawn."""
    scale = max(1, DISPLAY // rgb.shape[0])
    img = upscale(rgb, scale)
    if mask is not None and np.any(mask):
        img = tint_mask(img, upscale(np.asarray(mask) > 0.5, scale), TINT, ALPHA)
    if plan is not None and calib is not None and calib.get("mount") == "base":
        path = np.asarray(plan, float)
        overlays = [Overlay("plan", path, Style.POLYLINE, PLAN_COLOR),
                    Overlay("interaction point", path[-1:], Style.MARKER, GOAL_COLOR)]
        img = draw_overlays(img, overlays, dict(calib), None, scale=scale)
    return img


def jpeg(img: NDArray[np.uint8], quality: int = 85) -> bytes:
    """JPEG bytes of an RGB image."""
    cv2 = require("cv2")
    ok, buf = cv2.imencode(".jpg", img[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("OpenCV could not encode a JPEG")
    return buf.tobytes()
