"""Training-time augmentation: random shifts of each camera view together with its target mask.

A policy fitted to a few demonstrations sees the scene only as they framed it; in closed loop a
grasp a centimetre off-centre moves the object in the wrist view by several pixels and the
Progress Head, which never saw it there, stays below its threshold. Shifting every view by a
random integer offset (DrQ's random shift: pad by replicating the border, crop back at a random
offset) is the standard remedy. A view's target mask moves with its image, so the mask still
covers the target.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor

from rrs.core.errors import ConfigError


def random_shift(
    images: Tensor, masks: Tensor, pad: int, generator: torch.Generator | None = None
) -> tuple[Tensor, Tensor]:
    """Translate every (sample, view) by an offset drawn uniformly from [-pad, pad]^2 pixels.

    Args:
        images: (B, V, C, H, W) images.
        masks: (B, V, H, W) target masks of the same views.
        pad: Largest shift, pixels; 0 returns the inputs.
        generator: Source of the offsets.

    Returns:
        The shifted images and masks, shapes and dtypes as given; pixels shifted in from
        outside the frame repeat the border.
    """
    if pad < 0:
        raise ConfigError(f"pad={pad}: a shift is at least 0 pixels")
    if images.shape[:2] != masks.shape[:2] or images.shape[-2:] != masks.shape[-2:]:
        raise ConfigError(f"images {tuple(images.shape)} and masks {tuple(masks.shape)} do not "
                          "describe the same views")  # fmt: skip
    if pad == 0:
        return images, masks
    b, v, c, h, w = images.shape
    x = torch.cat([images.float(), masks.float()[:, :, None]], dim=2).reshape(b * v, c + 1, h, w)
    x = F.pad(x, (pad, pad, pad, pad), mode="replicate")
    off = torch.randint(0, 2 * pad + 1, (b * v, 2), device=images.device, generator=generator)
    rows = off[:, :1] + torch.arange(h, device=images.device)  # (N, H)
    cols = off[:, 1:] + torch.arange(w, device=images.device)  # (N, W)
    n = torch.arange(b * v, device=images.device)[:, None, None]
    out = x.permute(0, 2, 3, 1)[n, rows[:, :, None], cols[:, None, :]]  # (N, H, W, C + 1)
    out = out.permute(0, 3, 1, 2).reshape(b, v, c + 1, h, w)
    return out[:, :, :c].to(images.dtype), out[:, :, c].to(masks.dtype)
