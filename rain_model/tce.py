"""Target-adaptive Cross-view Encoder (TCE): TarLN per view (Eq. 1), one cross-view block (Eq. 2).

TarLN(f, m) = gamma(m) * LN(f) + beta(m), with per-pixel gamma, beta in R^{h x w x d} from a
spatial MLP on the target mask resized to the feature grid. gamma is parametrised as
``1 + delta_gamma`` so a zero modulation leaves plain (affine-free) LayerNorm. The cross-view
block lets each view query the concatenation of the other views (with three views, the other
two), then applies self-attention and an FFN, all pre-norm and residual; its weights are shared
by the views. With a single view the cross-attention step is skipped.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from rain_model.layers import Attention, FeedForward


class TarLN(nn.Module):
    """Target-aware LayerNorm of one view.

    Args:
        dim: Feature width d.
        hidden: Channels of the spatial MLP (3x3 conv, GELU, 1x1 conv).
    """

    def __init__(self, dim: int, hidden: int):
        super().__init__()
        self.norm = nn.LayerNorm(dim, elementwise_affine=False)
        self.spatial_mlp = nn.Sequential(
            nn.Conv2d(1, hidden, 3, padding=1), nn.GELU(), nn.Conv2d(hidden, 2 * dim, 1)
        )

    def forward(self, f: Tensor, m: Tensor) -> Tensor:
        """Modulate features ``f`` (B, h*w, d) by the grid mask ``m`` (B, h, w) in [0, 1]."""
        gamma, beta = self.spatial_mlp(m[:, None].to(f.dtype)).chunk(2, dim=1)  # (B, d, h, w)
        gamma, beta = gamma.flatten(2).transpose(1, 2), beta.flatten(2).transpose(1, 2)
        return (1 + gamma) * self.norm(f) + beta


def masks_to_grid(masks: Tensor, grid: int) -> Tensor:
    """Resize binary masks (B, V, H, W) to the feature grid (B, V, grid, grid) by area.

    Each grid cell holds the fraction of its pixels that belong to the target.
    """
    b, v, h, w = masks.shape
    cells = F.interpolate(masks.reshape(b * v, 1, h, w).float(), size=(grid, grid), mode="area")
    return cells.view(b, v, grid, grid)


class CrossViewBlock(nn.Module):
    """CrossAttn(view, other views) -> SelfAttn -> FFN, pre-norm residual (Eq. 2)."""

    def __init__(self, dim: int, num_heads: int, head_dim: int, mlp_ratio: float):
        super().__init__()
        self.norm_q, self.norm_kv = nn.LayerNorm(dim), nn.LayerNorm(dim)
        self.cross = Attention(dim, num_heads, head_dim)
        self.norm_self = nn.LayerNorm(dim)
        self.self_attn = Attention(dim, num_heads, head_dim)
        self.norm_ffn = nn.LayerNorm(dim)
        self.ffn = FeedForward(dim, mlp_ratio)

    def forward(self, views: Sequence[Tensor]) -> list[Tensor]:
        """Update every view (each (B, L_v, D)) from the pre-block features of the others."""
        out = []
        for i, x in enumerate(views):
            if len(views) > 1:
                others = torch.cat([u for j, u in enumerate(views) if j != i], dim=1)
                x = x + self.cross(self.norm_q(x), self.norm_kv(others))
            x = x + self.self_attn(self.norm_self(x))
            out.append(x + self.ffn(self.norm_ffn(x)))
        return out


class TCE(nn.Module):
    """TarLN per view, projection to the model width, view embeddings, one cross-view block.

    Args:
        num_views: V.
        feature_dim: Encoder token width d.
        dim: Context width D.
        num_heads, head_dim, mlp_ratio: Cross-view block sizes.
        tarln_hidden: Spatial-MLP channels of TarLN.
    """

    def __init__(
        self,
        num_views: int,
        feature_dim: int,
        dim: int,
        *,
        num_heads: int,
        head_dim: int,
        mlp_ratio: float,
        tarln_hidden: int,
    ):
        super().__init__()
        self.tarln = nn.ModuleList(TarLN(feature_dim, tarln_hidden) for _ in range(num_views))
        self.proj = nn.Linear(feature_dim, dim)
        self.view_embedding = nn.Parameter(torch.randn(num_views, dim) * 0.02)
        self.block = CrossViewBlock(dim, num_heads, head_dim, mlp_ratio)

    def forward(self, features: Tensor, masks: Tensor) -> Tensor:
        """Target-aware context phi = [f~_1; ...; f~_V].

        Args:
            features: Encoder tokens (B, V, h*w, d).
            masks: Grid masks (B, V, h, w) in [0, 1].

        Returns:
            Context (B, V*h*w, D).
        """
        views = [
            self.proj(tarln(features[:, v], masks[:, v])) + self.view_embedding[v]
            for v, tarln in enumerate(self.tarln)
        ]
        return torch.cat(self.block(views), dim=1)
