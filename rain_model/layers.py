"""Building blocks shared by TCE and PlanDiT: attention, feed-forward, flow-time embedding."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn

KV = tuple[Tensor, Tensor]


class Attention(nn.Module):
    """Multi-head (cross-)attention at inner width ``num_heads * head_dim``.

    Args:
        dim: Query (and output) width D.
        num_heads: Heads.
        head_dim: Width per head.
        kv_dim: Key/value input width; defaults to ``dim``.
    """

    def __init__(self, dim: int, num_heads: int, head_dim: int, kv_dim: int | None = None):
        super().__init__()
        inner = num_heads * head_dim
        self.num_heads = num_heads
        self.head_dim = head_dim
        self.q = nn.Linear(dim, inner)
        self.kv = nn.Linear(kv_dim or dim, 2 * inner)
        self.out = nn.Linear(inner, dim)

    def _split(self, x: Tensor) -> Tensor:
        b, n, _ = x.shape
        return x.view(b, n, self.num_heads, self.head_dim).transpose(1, 2)

    def project_kv(self, source: Tensor) -> KV:
        """Keys and values of ``source`` (B, L, kv_dim), each (B, heads, L, head_dim).

        Computing them once lets the flow sampler reuse the context across Euler steps.
        """
        k, v = self.kv(source).chunk(2, dim=-1)
        return self._split(k), self._split(v)

    def forward(
        self,
        x: Tensor,
        source: Tensor | None = None,
        *,
        kv: KV | None = None,
        mask: Tensor | None = None,
    ) -> Tensor:
        """Attend from ``x`` (B, Lq, D) to ``source`` (default: ``x``) or precomputed ``kv``.

        Args:
            x: Queries (B, Lq, D).
            source: Key/value tokens (B, Lk, kv_dim); ignored when ``kv`` is given.
            kv: Precomputed keys and values from :meth:`project_kv`.
            mask: Boolean (Lq, Lk), True where a query may attend to a key.

        Returns:
            (B, Lq, D).
        """
        q = self._split(self.q(x))
        k, v = kv if kv is not None else self.project_kv(x if source is None else source)
        o = F.scaled_dot_product_attention(q, k, v, attn_mask=mask)
        b, _, n, _ = o.shape
        return self.out(o.transpose(1, 2).reshape(b, n, self.num_heads * self.head_dim))


class FeedForward(nn.Sequential):
    """Two-layer GELU MLP ``dim -> ratio * dim -> dim``."""

    def __init__(self, dim: int, ratio: float):
        hidden = int(dim * ratio)
        super().__init__(
            nn.Linear(dim, hidden), nn.GELU(approximate="tanh"), nn.Linear(hidden, dim)
        )


class FlowTimeEmbedding(nn.Module):
    """Sinusoidal embedding of the flow time tau in [0, 1] followed by an MLP -> (B, D)."""

    def __init__(self, dim: int, frequencies: int = 128):
        super().__init__()
        self.frequencies = frequencies
        self.mlp = nn.Sequential(nn.Linear(2 * frequencies, dim), nn.SiLU(), nn.Linear(dim, dim))

    def forward(self, tau: Tensor) -> Tensor:
        """Embed tau (B,) -> (B, D); tau is scaled by 1000 as in DiT's timestep embedding."""
        half = torch.arange(self.frequencies, device=tau.device, dtype=torch.float32)
        freqs = torch.exp(-math.log(10_000.0) * half / self.frequencies)
        angles = 1000.0 * tau.float()[:, None] * freqs[None]
        return self.mlp(torch.cat([angles.cos(), angles.sin()], dim=-1))


def modulate(x: Tensor, shift: Tensor, scale: Tensor) -> Tensor:
    """adaLN modulation ``x * (1 + scale) + shift`` with (B, D) shift/scale over (B, L, D)."""
    return x * (1 + scale[:, None]) + shift[:, None]
