"""What the Act page shows of one camera: the image, the target mask tinted, the plan.

The image is enlarged (nearest pixel) to about :data:`DISPLAY` pixels, the target mask
tinted over it with its outline, and the plan's waypoints (base frame, m) drawn where a
camera fixed to the base sees them (its calibration, :mod:`examples.cameras`); cameras
on the arm show the mask only. Frames go to the page as JPEG.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require

DISPLAY = 288  # px, the enlarged image's side
TINT = np.array([255, 0, 200], np.float32)  # magenta
ALPHA = 0.45


def project(points: NDArray[np.float64], calib: Mapping[str, Any]) -> NDArray[np.float64]:
    """Pixel (x, y) (N, 2) of base-frame points (N, 3) m; NaN behind the camera."""
    t = np.linalg.inv(np.asarray(calib["T_mount_cam"], float))
    cam = np.asarray(points, float) @ t[:3, :3].T + t[:3, 3]
    z = np.where(cam[:, 2] > 1e-6, cam[:, 2], np.nan)
    return np.stack([calib["fx"] * cam[:, 0] / z + calib["cx"],
                     calib["fy"] * cam[:, 1] / z + calib["cy"]], axis=1)  # fmt: skip


def compose(rgb: NDArray[np.uint8], mask: NDArray[Any] | None,
            plan: NDArray[np.float64] | None = None,
            calib: Mapping[str, Any] | None = None) -> NDArray[np.uint8]:  # fmt: skip
    """The enlarged image (S, S, 3) with the mask tinted and the plan drawn."""
    cv2 = require("cv2")
    h = rgb.shape[0]
    scale = max(1, DISPLAY // h)
    img = np.repeat(np.repeat(rgb, scale, 0), scale, 1).astype(np.float32)
    if mask is not None and np.any(mask):
        m = np.repeat(np.repeat(np.asarray(mask) > 0.5, scale, 0), scale, 1)
        img[m] = (1 - ALPHA) * img[m] + ALPHA * TINT
        edge = m & ~(cv2.erode(m.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0)
        img[edge] = TINT
    out = np.ascontiguousarray(img.clip(0, 255).astype(np.uint8))
    if plan is not None and calib is not None and calib.get("mount") == "base":
        px = project(plan, calib) * scale
        pts = [(int(x), int(y)) for x, y in px if np.isfinite(x) and np.isfinite(y)]
        for a, b in zip(pts, pts[1:], strict=False):
            cv2.line(out, a, b, (255, 220, 0), 1, cv2.LINE_AA)
        for i, p in enumerate(pts):
            last = i == len(pts) - 1
            cv2.circle(out, p, 5 if last else 3, (255, 220, 0) if not last else (0, 255, 255),
                       -1, cv2.LINE_AA)  # fmt: skip
    return out


def jpeg(img: NDArray[np.uint8], quality: int = 85) -> bytes:
    """JPEG bytes of an RGB image."""
    cv2 = require("cv2")
    ok, buf = cv2.imencode(".jpg", img[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("OpenCV could not encode a JPEG")
    return buf.tobytes()
