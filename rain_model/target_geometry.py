"""Target geometry tokens: where each view's target is, read off the full-resolution mask.

An extension of the paper's TCE (``ModelConfig.target_geometry``). TarLN sees the mask on
the encoder's feature grid (rain-tiny: 4 x 4 cells, each about 15 cm of table). This module
adds one token per view that holds where the target lies, at the mask's own resolution. For
a binary mask m (H, W) with pixel centres (u, v) in [-1, 1]^2:

    s   = sum(m) / (H W)                                  its area (0: not in view)
    c   = sum(m (u, v)) / sum(m)                          its centroid (spatial soft-argmax)
    Sig = sum(m ((u, v) - c)^T ((u, v) - c)) / sum(m)     its second moments (extent)

It also adds K spatial-softmax keypoints of the view's TCE features (Levine et al. 2016, as
robomimic and Diffusion Policy use them): per channel k of a 1x1 projection, the softmax over
the h x w grid gives an expected position (x_k, y_k). A view's
[present, sqrt(s), c, sqrt(Sig_xx), sqrt(Sig_yy), corr, x_1, y_1, ... x_K, y_K] goes through an
MLP, and a learned embedding of the view is added. The V tokens are appended to the TCE
context, so PlanDiT's cross-attention and the Progress Head read them beside the patches.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

#: Mask statistics per view: present, sqrt(area), centroid (2), std (2), correlation.
MASK_FEATURES = 7


def pixel_centres(n: int, like: Tensor) -> Tensor:
    """Centres of ``n`` pixels (or grid cells) in [-1, 1], dtype and device of ``like``."""
    return (torch.arange(n, device=like.device, dtype=like.dtype) + 0.5) / n * 2 - 1


def mask_moments(masks: Tensor) -> Tensor:
    """Per-view statistics (B, V, 7) of masks (B, V, H, W) in [0, 1] (binary, or area-resized
    and so fractional), coordinates in [-1, 1].

    A view whose mask is empty gives zeros (its ``present`` flag 0).
    """
    b, v, h, w = masks.shape
    m = masks.float()
    ys, xs = pixel_centres(h, m), pixel_centres(w, m)
    mass = m.sum(dim=(2, 3))  # (B, V)
    present = (mass > 0).to(m.dtype)
    safe = mass.clamp_min(1e-6)  # soft (area-resized) masks of small targets weigh < 1
    px, py = m.sum(dim=2), m.sum(dim=3)  # marginals over rows (B, V, W) and columns (B, V, H)
    cx, cy = (px * xs).sum(-1) / safe, (py * ys).sum(-1) / safe
    dx, dy = xs.view(1, 1, 1, w) - cx[..., None, None], ys.view(1, 1, h, 1) - cy[..., None, None]
    sxx = (m * dx * dx).sum(dim=(2, 3)) / safe
    syy = (m * dy * dy).sum(dim=(2, 3)) / safe
    sxy = (m * dx * dy).sum(dim=(2, 3)) / safe
    std_x, std_y = sxx.clamp_min(0).sqrt(), syy.clamp_min(0).sqrt()
    corr = sxy / (std_x * std_y).clamp_min(1e-6)
    area = (mass / (h * w)).sqrt()
    feats = torch.stack([present, area, cx, cy, std_x, std_y, corr], dim=-1)
    return feats * present[..., None]


def spatial_softmax(features: Tensor, grid: int) -> Tensor:
    """Expected (x, y) in [-1, 1] of each channel's softmax over the grid.

    Args:
        features: (B, V, grid*grid, K) keypoint logits, row-major over the grid.
        grid: h = w.

    Returns:
        (B, V, 2K): x_1, y_1, ..., x_K, y_K.
    """
    weights = features.softmax(dim=2)
    coords = pixel_centres(grid, features)
    ys, xs = torch.meshgrid(coords, coords, indexing="ij")
    x = (weights * xs.reshape(1, 1, -1, 1)).sum(dim=2)
    y = (weights * ys.reshape(1, 1, -1, 1)).sum(dim=2)
    return torch.stack([x, y], dim=-1).flatten(2)


class TargetGeometry(nn.Module):
    """Mask moments and feature keypoints of every view -> one context token per view.

    Args:
        num_views: V.
        dim: Width D of the TCE context.
        keypoints: K spatial-softmax keypoints per view (0: mask moments only).
    """

    def __init__(self, num_views: int, dim: int, keypoints: int):
        super().__init__()
        self.keypoints = keypoints
        self.to_logits = nn.Linear(dim, keypoints) if keypoints else None
        self.mlp = nn.Sequential(
            nn.Linear(MASK_FEATURES + 2 * keypoints, dim), nn.GELU(), nn.Linear(dim, dim)
        )
        self.view_embedding = nn.Parameter(torch.zeros(num_views, dim))

    def forward(self, context: Tensor, masks: Tensor, grid: int) -> Tensor:
        """Tokens (B, V, D) from the TCE context (B, V*h*w, D) and the masks (B, V, H, W)."""
        b, v = masks.shape[:2]
        parts = [mask_moments(masks).to(context.dtype)]
        if self.to_logits is not None:
            per_view = context.view(b, v, grid * grid, context.shape[-1])
            parts.append(spatial_softmax(self.to_logits(per_view), grid))
        return self.mlp(torch.cat(parts, dim=-1)) + self.view_embedding
