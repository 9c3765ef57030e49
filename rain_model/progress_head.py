"""Progress Head and the action-type embedding it shares with PlanDiT."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor, nn

from rrs.core.errors import ConfigError


class ActionTypeEmbedding(nn.Module):
    """e_c: a learned table, or a frozen CLIP text embedding of the word plus a learned projection.

    Args:
        num_types: Size of the action-type vocabulary.
        dim: Output width D.
        clip_dim: Width of the CLIP text features, or ``None`` for a learned table.
        text_features: (num_types, clip_dim) CLIP features; zeros when ``None`` (they are then
            expected from a checkpoint, where they are stored as a buffer).
    """

    text_features: Tensor

    def __init__(
        self, num_types: int, dim: int, *, clip_dim: int | None, text_features: Tensor | None
    ):
        super().__init__()
        self.uses_clip = clip_dim is not None
        self.embed: nn.Module
        if clip_dim is None:
            self.embed = nn.Embedding(num_types, dim)
        else:
            feats = torch.zeros(num_types, clip_dim) if text_features is None else text_features
            self.register_buffer("text_features", feats.detach().float().clone())
            self.embed = nn.Linear(clip_dim, dim)

    def forward(self, action_type: Tensor) -> Tensor:
        """Embed indices (B,) -> (B, D)."""
        if self.uses_clip:
            return self.embed(self.text_features[action_type])
        return self.embed(action_type)


@dataclass(frozen=True)
class Progress:
    """Progress Head outputs, one value per sample.

    Attributes:
        completion_logit: Logit of the completion probability y_hat (B,).
        distance: S_dist estimate in (0, 1) (B,).
        alignment: S_align estimate in (0, 1) (B,).
    """

    completion_logit: Tensor
    distance: Tensor
    alignment: Tensor

    @property
    def completion(self) -> Tensor:
        """Completion probability y_hat (B,)."""
        return torch.sigmoid(self.completion_logit)


class ProgressHead(nn.Module):
    """Mean-pooled TCE context + action-type embedding + state -> completion, S_dist, S_align.

    The proprioceptive state is an input (a deviation from the paper, which names pooled
    features and the action type only): at the end of a grasp or release the images barely
    change while the completion label flips, and the gripper width in the state is what tells
    "closed on the object" from "still closing".

    Args:
        dim: Width D of the context and of the type embedding.
        state_dim: Size S of the (normalised) state; 0 for no state input.
        hidden: Width of the MLP (default D).
    """

    def __init__(self, dim: int, state_dim: int = 0, hidden: int | None = None):
        super().__init__()
        hidden = hidden or dim
        self.state_dim = state_dim
        self.norm = nn.LayerNorm(dim)
        self.state_proj = nn.Linear(state_dim, dim) if state_dim else None
        width = (3 if state_dim else 2) * dim
        self.mlp = nn.Sequential(
            nn.Linear(width, hidden), nn.GELU(), nn.Linear(hidden, hidden), nn.GELU()
        )
        self.out = nn.Linear(hidden, 3)

    def forward(
        self, context: Tensor, type_embedding: Tensor, state: Tensor | None = None
    ) -> Progress:
        """context (B, L, D), type_embedding (B, D), normalised state (B, S) -> Progress."""
        parts = [self.norm(context.mean(dim=1)), type_embedding]
        if self.state_proj is not None:
            if state is None:
                raise ConfigError("this Progress Head takes the state: pass state (B, S)")
            parts.append(self.state_proj(state.to(type_embedding.dtype)))
        out = self.out(self.mlp(torch.cat(parts, dim=-1))).float()
        return Progress(
            completion_logit=out[:, 0],
            distance=torch.sigmoid(out[:, 1]),
            alignment=torch.sigmoid(out[:, 2]),
        )
