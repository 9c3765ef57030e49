"""PlanDiT: the plan-guided diffusion transformer that predicts the flow velocity of [P; A].

Token layout E = [e_c; e_q; e_p (N plan); e_a (H action)]: the action-type embedding, the
proprioception embedding, and the noisy plan waypoints and actions of flow matching. Each
block is adaLN-Zero conditioned on the flow time tau (``time_conditioning="adaln_zero"``: a
(D, 9D) modulation per block, as DiT; ``"adaln_single"``: one (D, 9D) modulation shared by
every block plus a learned per-block offset, as PixArt-alpha, 9 D^2 fewer parameters per
block; the paper does not say how tau enters) and applies masked self-attention,
cross-attention to the TCE context and an FFN. The self-attention mask is asymmetric: action
tokens see every token, the condition and plan tokens never see action tokens, so the plan
prediction does not depend on the (noisy) actions at all.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from rain_model.configuration_rain import TIME_CONDITIONINGS
from rain_model.layers import KV, Attention, FeedForward, FlowTimeEmbedding, modulate
from rrs.core.errors import choice_error

NUM_CONDITION_TOKENS = 2  # e_c, e_q


def asymmetric_mask(plan_size: int, chunk_size: int, device: torch.device | None = None) -> Tensor:
    """Boolean (L, L) self-attention mask, True where query row i may attend to key column j.

    L = 2 + N + H. Rows of condition and plan tokens are False on the action columns.
    """
    n_pre = NUM_CONDITION_TOKENS + plan_size
    size = n_pre + chunk_size
    mask = torch.ones(size, size, dtype=torch.bool, device=device)
    mask[:n_pre, n_pre:] = False
    return mask


class DiTBlock(nn.Module):
    """adaLN-Zero block: masked self-attention, cross-attention to the context, FFN.

    With ``own_modulation=False`` the block takes the 9 modulations (B, 9D) from a shared
    layer and adds its own learned offset (9D,), zero-initialised (adaLN-single).
    """

    def __init__(self, dim: int, num_heads: int, head_dim: int, mlp_ratio: float, *,
                 own_modulation: bool = True):  # fmt: skip
        super().__init__()
        self.norms = nn.ModuleList(nn.LayerNorm(dim, elementwise_affine=False) for _ in range(3))
        self.self_attn = Attention(dim, num_heads, head_dim)
        self.cross = Attention(dim, num_heads, head_dim)
        self.ffn = FeedForward(dim, mlp_ratio)
        self.ada: nn.Linear | None = nn.Linear(dim, 9 * dim) if own_modulation else None
        if self.ada is not None:
            nn.init.zeros_(self.ada.weight)
            nn.init.zeros_(self.ada.bias)
        else:
            self.ada_offset = nn.Parameter(torch.zeros(9 * dim))

    def forward(self, x: Tensor, cond: Tensor, kv: KV, mask: Tensor) -> Tensor:
        """x (B, L, D), kv context keys/values, mask (L, L); cond is the flow-time embedding
        (B, D), or the shared modulations (B, 9D) of adaLN-single."""
        raw = self.ada(F.silu(cond)) if self.ada is not None else cond + self.ada_offset
        mods = raw.chunk(9, dim=-1)
        h = modulate(self.norms[0](x), mods[0], mods[1])
        x = x + mods[2][:, None] * self.self_attn(h, mask=mask)
        h = modulate(self.norms[1](x), mods[3], mods[4])
        x = x + mods[5][:, None] * self.cross(h, kv=kv)
        h = modulate(self.norms[2](x), mods[6], mods[7])
        return x + mods[8][:, None] * self.ffn(h)


class PlanDiT(nn.Module):
    """Velocity field V(x^tau, phi, q, c) of the plan (N, 3) and action chunk (H, A).

    Args:
        dim: Token width D (also the TCE context width).
        state_dim: Proprioception size.
        action_dim: A.
        plan_size: N.
        chunk_size: H.
        num_blocks, num_heads, head_dim, mlp_ratio: Transformer sizes.
        time_conditioning: ``"adaln_zero"`` (per block) or ``"adaln_single"`` (shared).
    """

    def __init__(
        self,
        dim: int,
        *,
        state_dim: int,
        action_dim: int,
        plan_size: int,
        chunk_size: int,
        num_blocks: int,
        num_heads: int,
        head_dim: int,
        mlp_ratio: float,
        time_conditioning: str = "adaln_zero",
    ):
        super().__init__()
        if time_conditioning not in TIME_CONDITIONINGS:
            raise choice_error("time_conditioning", time_conditioning, TIME_CONDITIONINGS)
        own = time_conditioning == "adaln_zero"
        self.shared_ada: nn.Linear | None = None if own else nn.Linear(dim, 9 * dim)
        if self.shared_ada is not None:
            nn.init.zeros_(self.shared_ada.weight)
            nn.init.zeros_(self.shared_ada.bias)
        self.plan_size, self.chunk_size = plan_size, chunk_size
        self.state_embed = nn.Sequential(nn.Linear(state_dim, dim), nn.SiLU(), nn.Linear(dim, dim))
        self.plan_embed = nn.Linear(3, dim)
        self.action_embed = nn.Linear(action_dim, dim)
        n_tokens = NUM_CONDITION_TOKENS + plan_size + chunk_size
        self.pos = nn.Parameter(torch.randn(n_tokens, dim) * 0.02)
        self.time = FlowTimeEmbedding(dim)
        self.blocks: Sequence[DiTBlock] = nn.ModuleList(  # type: ignore[assignment]
            DiTBlock(dim, num_heads, head_dim, mlp_ratio, own_modulation=own)
            for _ in range(num_blocks)
        )
        self.final_norm = nn.LayerNorm(dim, elementwise_affine=False)
        self.final_ada = nn.Linear(dim, 2 * dim)
        self.plan_out = nn.Linear(dim, 3)
        self.action_out = nn.Linear(dim, action_dim)
        for layer in (self.final_ada, self.plan_out, self.action_out):
            nn.init.zeros_(layer.weight)
            nn.init.zeros_(layer.bias)
        self.register_buffer("mask", asymmetric_mask(plan_size, chunk_size), persistent=False)

    def context_kv(self, context: Tensor) -> list[KV]:
        """Per-block cross-attention keys/values of the context (B, L_c, D), computed once."""
        return [block.cross.project_kv(context) for block in self.blocks]

    def forward(
        self,
        plan: Tensor,
        actions: Tensor,
        tau: Tensor,
        *,
        type_embedding: Tensor,
        state: Tensor,
        kv: list[KV],
    ) -> tuple[Tensor, Tensor]:
        """Velocities of the noisy plan (B, N, 3) and actions (B, H, A) at flow time tau (B,).

        Args:
            plan: Noisy normalised plan x_P^tau (B, N, 3).
            actions: Noisy normalised actions x_A^tau (B, H, A).
            tau: Flow time (B,), 0 = noise, 1 = data.
            type_embedding: e_c (B, D).
            state: Normalised proprioception (B, state_dim).
            kv: :meth:`context_kv` of the TCE context.

        Returns:
            (v_P (B, N, 3), v_A (B, H, A)).
        """
        tokens = torch.cat(
            [
                type_embedding[:, None],
                self.state_embed(state)[:, None],
                self.plan_embed(plan),
                self.action_embed(actions),
            ],
            dim=1,
        )
        x = tokens + self.pos
        cond = self.time(tau)
        block_cond = cond if self.shared_ada is None else self.shared_ada(F.silu(cond))
        for block, block_kv in zip(self.blocks, kv, strict=True):
            x = block(x, block_cond, block_kv, self.mask)
        shift, scale = self.final_ada(F.silu(cond)).chunk(2, dim=-1)
        x = modulate(self.final_norm(x), shift, scale)
        start = NUM_CONDITION_TOKENS
        v_plan = self.plan_out(x[:, start : start + self.plan_size])
        v_actions = self.action_out(x[:, start + self.plan_size :])
        return v_plan, v_actions
