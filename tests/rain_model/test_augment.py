"""Random shift: each view moves by an integer offset within the pad, its mask with it."""

from __future__ import annotations

import pytest

torch = pytest.importorskip("torch")

from rain_model.augment import random_shift  # noqa: E402
from rrs.core.errors import ConfigError  # noqa: E402


def _dot_views(b: int, v: int, size: int) -> tuple[torch.Tensor, torch.Tensor]:
    """One bright pixel per view at the centre of the image and of the mask."""
    images = torch.zeros(b, v, 3, size, size)
    masks = torch.zeros(b, v, size, size, dtype=torch.uint8)
    images[..., size // 2, size // 2] = 1.0
    masks[..., size // 2, size // 2] = 1
    return images, masks


def test_each_view_moves_within_the_pad_and_its_mask_moves_with_it():
    images, masks = _dot_views(64, 2, 16)
    out_i, out_m = random_shift(images, masks, 3, torch.Generator().manual_seed(0))
    assert out_i.shape == images.shape and out_i.dtype == images.dtype
    assert out_m.shape == masks.shape and out_m.dtype == masks.dtype
    offsets = set()
    for b in range(64):
        for v in range(2):
            (yi, xi), (ym, xm) = (torch.nonzero(out_i[b, v, 0] > 0.5)[0].tolist(),
                                  torch.nonzero(out_m[b, v])[0].tolist())  # fmt: skip
            assert (yi, xi) == (ym, xm)  # the mask still covers its target
            dy, dx = yi - 8, xi - 8
            assert max(abs(dy), abs(dx)) <= 3
            assert int((out_i[b, v, 0] > 0.5).sum()) == 1 and int(out_m[b, v].sum()) == 1
            offsets.add((dy, dx))
    assert len(offsets) > 20  # 49 possible offsets, drawn per sample and per view


def test_the_border_is_repeated_and_zero_pad_is_the_identity():
    images = torch.arange(16.0).view(1, 1, 1, 4, 4).expand(1, 1, 3, 4, 4).contiguous()
    masks = torch.ones(1, 1, 4, 4)
    same_i, same_m = random_shift(images, masks, 0)
    assert same_i is images and same_m is masks
    out_i, out_m = random_shift(images, masks, 2, torch.Generator().manual_seed(1))
    assert set(out_i.unique().tolist()) <= set(images.unique().tolist())  # no new values
    assert bool((out_m == 1).all())  # a full mask stays full: the border repeats
    with pytest.raises(ConfigError, match="pad=-1"):
        random_shift(images, masks, -1)
