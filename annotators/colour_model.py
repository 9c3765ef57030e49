"""Colour appearance of one object: foreground/background RGB histograms and their posterior.

The tracker of :mod:`annotators.masks_opencv` learns, in the seed frame, a smoothed 3-D RGB
histogram of the object's pixels and one of every other pixel of the image, and scores any
frame by the posterior ``p(object | colour)`` per pixel. An object's colour survives what
defeats optical flow at 64 px (small size, fast motion, the gripper's fingers across it),
and a pixel of the gripper or the table scores low, so the masks stay *visible-only*.

The seed mask itself comes from the box: the pixels of the box whose colour is more likely
under the box's histogram than under the histogram of a ring of pixels around the box,
refined twice (a GrabCut without the smoothness term, robust on boxes of a few pixels).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import gaussian_filter

from rrs.core.errors import ConfigError


def _index(img: NDArray[np.uint8], bins: int) -> NDArray[np.int64]:
    """Histogram cell (H, W) of every pixel of an RGB image.

    The axes are chromaticity r / (r + g + b), g / (r + g + b) (shadows and shading keep
    it) and brightness, so an object in the arm's shadow still scores as itself.
    """
    c = img.astype(np.float32) + 8.0
    total = c.sum(axis=-1)
    r = np.minimum((c[..., 0] / total * bins).astype(np.int64), bins - 1)
    g = np.minimum((c[..., 1] / total * bins).astype(np.int64), bins - 1)
    v = np.minimum((total - 24.0) * bins / 766.0, bins - 1).astype(np.int64)
    return (r * bins + g) * bins + v


def _density(cells: NDArray[np.int64], bins: int, sigma: float) -> NDArray[np.float64]:
    """Smoothed, normalised histogram (bins**3,) of histogram cells."""
    h = np.bincount(cells.ravel(), minlength=bins**3).astype(np.float64).reshape((bins,) * 3)
    if sigma > 0:
        h = gaussian_filter(h, sigma, mode="constant")
    total = h.sum()
    return (h / total).ravel() if total > 0 else h.ravel()


@dataclass(frozen=True)
class ColourModel:
    """Posterior ``p(object | colour)`` per histogram cell.

    Attributes:
        bins: Histogram cells per RGB channel.
        posterior: (bins**3,) probability of the object per cell, in [0, 1].
    """

    bins: int
    posterior: NDArray[np.float64]

    @classmethod
    def learn(
        cls,
        img: NDArray[np.uint8],
        fg: NDArray[np.bool_],
        bg: NDArray[np.bool_],
        *,
        bins: int = 16,
        sigma: float = 1.0,
        prior: float = 0.5,
        shading: tuple[float, ...] = (1.0,),
    ) -> ColourModel:
        """Model from an image (H, W, 3) uint8 and foreground/background pixel masks (H, W).

        Args:
            img: RGB image.
            fg: The object's pixels (at least one).
            bg: Pixels that are not the object (at least one).
            bins: Cells per channel.
            sigma: Gaussian smoothing of the histograms, in cells.
            prior: Prior probability of the object.
            shading: Brightness factors the object's pixels are also learnt at (shadows).
        """
        if not fg.any() or not bg.any():
            raise ConfigError("a colour model needs foreground and background pixels")
        cells = _index(img, bins)
        p_bg = _density(cells[bg], bins, sigma)
        p_fg = np.zeros_like(p_bg)
        for k in shading:  # the object's colours in the arm's shadow are still the object
            shaded = _index(np.clip(img.astype(np.float32) * k, 0, 255).astype(np.uint8), bins)
            p_fg += _density(shaded[fg], bins, sigma) / len(shading)
        num = prior * p_fg
        den = num + (1.0 - prior) * p_bg
        post = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
        return cls(bins, post)

    def probability(self, img: NDArray[np.uint8]) -> NDArray[np.float32]:
        """Per-pixel posterior (H, W) float32 of an RGB image (H, W, 3) uint8."""
        return self.of_cells(_index(img, self.bins))

    def of_cells(self, cells: NDArray[np.integer]) -> NDArray[np.float32]:
        """The posterior of pixels given by their histogram cells (:func:`colour_cells`)."""
        return self.posterior[cells].astype(np.float32)


def colour_cells(img: NDArray[np.uint8], bins: int) -> NDArray[np.uint16]:
    """Histogram cell of every pixel of RGB images (..., 3): what every object's colour model
    of ``bins`` cells per axis looks up, so several objects of one clip share it."""
    return _index(img, bins).astype(np.uint16)


def seed_mask(
    img: NDArray[np.uint8], box: tuple[int, int, int, int], *, ring: int = 3, rounds: int = 2
) -> NDArray[np.bool_]:
    """The object's pixels (H, W) inside ``box`` (x0, y0, x1, y1) of an RGB image.

    Pixels of the box more likely under the box's colours than under those of a ``ring``-px
    band around it; re-estimated ``rounds`` times from the current mask; the largest
    connected part is kept. Falls back to the whole box when under half of it remains (an
    object fills well over half of its tight box; less means the colours mixed it up).
    """
    from scipy.ndimage import label

    h, w = img.shape[:2]
    x0, y0, x1, y1 = box
    inside = np.zeros((h, w), bool)
    inside[y0:y1, x0:x1] = True
    band = np.zeros((h, w), bool)
    band[max(y0 - ring, 0) : y1 + ring, max(x0 - ring, 0) : x1 + ring] = True
    band &= ~inside
    if not band.any():  # the box is the whole image
        return inside
    mask: NDArray[np.bool_] = inside
    for _ in range(rounds):
        model = ColourModel.learn(img, mask, band, bins=16, sigma=1.0)
        mask = inside & (model.probability(img) > 0.5)
        if not mask.any():
            return inside
    lab, n = label(mask)
    if n > 1:
        sizes = np.bincount(lab.ravel())[1:]
        mask = lab == 1 + int(np.argmax(sizes))
    return mask if mask.sum() * 2 >= inside.sum() else inside
