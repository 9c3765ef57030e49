"""An object's pixels in its seed box from its outline, when its colours do not tell it apart.

A drawer is made of the cabinet's wood, and the table around it has the same tan: the
colour test of :func:`annotators.colour_model.seed_mask` finds too little of it. Its
*outline* still sets it apart: the box is tight, so nothing of the object lies outside it,
and whatever in the box joins the pixels around the box without crossing an edge is
something else (the table, the cabinet's front).

Each pixel gets a *barrier*: over every 4-connected path from it to a ``ring`` of pixels
around the box, the smallest possible largest colour step (max over RGB channels of the
absolute difference of neighbours). The pixels of barrier ``>= tau`` are cut off from the
surround by an edge of contrast ``tau``. Raising ``tau`` along a ladder, the cut-off share
of the box falls in steps; the largest step, while at least ``min_fill`` of the box remains,
is where the object's own outline gives way (it leaks into the surround at once), so the
share just before it is the object.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import binary_fill_holes, label

#: Contrast thresholds tried (8-bit colour steps).
LADDER = (2, 3, 4, 5, 6, 7, 8, 10, 12, 14, 16, 20, 25, 30, 40)


def barrier(img: NDArray[np.uint8], ring: NDArray[np.bool_]) -> NDArray[np.float32]:
    """Smallest largest colour step (H, W) on a 4-connected path to a ``ring`` pixel.

    Args:
        img: RGB image (H, W, 3) uint8.
        ring: (H, W) start pixels (barrier 0); at least one.
    """
    c = img.astype(np.int16)
    dv = np.abs(c[1:] - c[:-1]).max(axis=-1).astype(np.float32)  # (H-1, W)
    dh = np.abs(c[:, 1:] - c[:, :-1]).max(axis=-1).astype(np.float32)  # (H, W-1)
    b = np.where(ring, 0.0, np.inf).astype(np.float32)
    while True:  # relax until no path improves (at most the region's diameter rounds)
        old = b.copy()
        b[1:] = np.minimum(b[1:], np.maximum(b[:-1], dv))
        b[:-1] = np.minimum(b[:-1], np.maximum(b[1:], dv))
        b[:, 1:] = np.minimum(b[:, 1:], np.maximum(b[:, :-1], dh))
        b[:, :-1] = np.minimum(b[:, :-1], np.maximum(b[:, 1:], dh))
        if np.array_equal(b, old):
            return b


def outline_mask(
    img: NDArray[np.uint8],
    box: tuple[int, int, int, int],
    *,
    ring: int = 2,
    min_fill: float = 0.5,
) -> NDArray[np.bool_] | None:
    """The object's pixels (H, W) in ``box`` (x0, y0, x1, y1) by its outline, or ``None``.

    ``None`` when the box touches no pixel outside it (it is the whole image) or no step of
    the ladder leaves ``min_fill`` of the box. The result is the largest connected part,
    holes filled.

    Args:
        img: RGB image (H, W, 3) uint8.
        box: Pixel box, exclusive upper corner.
        ring: Width (px) of the band around the box the surround is read from.
        min_fill: Smallest share of its tight box an object covers.
    """
    h, w = img.shape[:2]
    x0, y0, x1, y1 = box
    gy0, gy1, gx0, gx1 = max(y0 - ring, 0), min(y1 + ring, h), max(x0 - ring, 0), min(x1 + ring, w)
    inside = np.zeros((gy1 - gy0, gx1 - gx0), bool)
    inside[y0 - gy0 : y1 - gy0, x0 - gx0 : x1 - gx0] = True
    if inside.all():
        return None
    b = barrier(img[gy0:gy1, gx0:gx1], ~inside)[inside]
    share = np.array([(b >= t).mean() for t in LADDER])
    drops = np.where(share[:-1] >= min_fill, share[:-1] - share[1:], -1.0)
    k = int(np.argmax(drops))
    if drops[k] < 0:
        return None
    cut = np.zeros(inside.shape, bool)
    cut[inside] = b >= LADDER[k]
    lab, n = label(cut)
    if n > 1:
        cut = lab == 1 + int(np.argmax(np.bincount(lab.ravel())[1:]))
    out = np.zeros((h, w), bool)
    out[gy0:gy1, gx0:gx1] = binary_fill_holes(cut)
    return out
