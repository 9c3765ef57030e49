"""GrabCut around a small tracked object's mask: the border of a few-dozen-pixel mask is
most of it, and GrabCut's colour models and smoothness place it better than a threshold."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def refine_grabcut(
    cv2: Any,
    img: NDArray[np.uint8],
    visible: NDArray[np.bool_],
    prob: NDArray[np.float32],
    *,
    iterations: int,
) -> NDArray[np.bool_]:
    """GrabCut around a small object's mask (H, W); the mask itself if it leaks or vanishes.

    Probable foreground: ``visible``; certain foreground: its pixels of posterior > 0.9;
    probable background: a 6-px ring; background beyond. The result is kept within 2 px of
    ``visible`` and between 0.6 and 1.6 times its area.
    """
    ys, xs = np.nonzero(visible)  # row-major: ys ascending
    # GrabCut's window: the box of the ring, the mask's box grown by 6 px (a 3 x 3 dilation
    # 6 times), cut to the image
    r0, r1 = max(int(ys[0]) - 6, 0), min(int(ys[-1]) + 7, visible.shape[0])
    c0, c1 = max(int(xs.min()) - 6, 0), min(int(xs.max()) + 7, visible.shape[1])
    vis, prob = visible[r0:r1, c0:c1], prob[r0:r1, c0:c1]
    k = np.ones((3, 3), np.uint8)
    v8 = vis.astype(np.uint8)
    near = cv2.dilate(v8, k, iterations=2) > 0
    ring = cv2.dilate(v8, k, iterations=6) > 0
    gc = np.full(vis.shape, cv2.GC_BGD, np.uint8)
    gc[ring] = cv2.GC_PR_BGD
    gc[vis] = cv2.GC_PR_FGD
    gc[vis & (prob > 0.9)] = cv2.GC_FGD
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    cv2.setRNGSeed(0)  # GrabCut's k-means draws from OpenCV's global RNG: deterministic
    try:
        cv2.grabCut(np.ascontiguousarray(img[r0:r1, c0:c1]), gc, None, bgd, fgd, iterations,
                    cv2.GC_INIT_WITH_MASK)  # fmt: skip
    except cv2.error:  # degenerate window (one colour): keep the mask
        return visible
    fg = ((gc == cv2.GC_FGD) | (gc == cv2.GC_PR_FGD)) & near
    a, b = int(np.count_nonzero(fg)), int(np.count_nonzero(vis))
    if not 0.6 * b <= a <= 1.6 * b:
        return visible
    out = np.zeros_like(visible)
    out[r0:r1, c0:c1] = fg
    return out
