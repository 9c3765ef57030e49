"""The RAIN network: frozen DINOv2 -> TCE -> PlanDiT (flow matching) and Progress Head.

    images (B, V, 3, H, W), masks (B, V, H, W)
        -> VisionEncoder (frozen)            tokens (B, V, h*w, d)
        -> TCE (TarLN per view, cross-view)  context phi (B, V*h*w, D)
        [+ target geometry tokens]           (B, V*h*w + V, D) with ``target_geometry``
    phi, state q, action type c
        -> PlanDiT velocity field            v([P; A]^tau, tau)   -- 4 Euler steps at rollout
        -> Progress Head                     completion, S_dist, S_align

Everything the network predicts is in normalised units inside; :meth:`RainModel.predict`
returns the plan in metres (robot base frame) and the chunk in the dataset's action units.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import torch
from torch import Tensor, nn

from rain_model.configuration_rain import ModelConfig
from rain_model.encoders import VisionEncoder, clip_word_features, load_dinov2
from rain_model.normalize import Normalizer, NormStats
from rain_model.plan_dit import PlanDiT
from rain_model.progress_head import ActionTypeEmbedding, Progress, ProgressHead
from rain_model.target_geometry import TargetGeometry
from rain_model.tce import TCE, masks_to_grid
from rrs.core.errors import ConfigError


@dataclass(frozen=True)
class Prediction:
    """One policy query's outputs.

    Attributes:
        plan: Waypoints (B, N, 3) in metres, robot base frame; the last is the interaction point.
        chunk: Actions (B, H, A) in the dataset's action units.
        progress: Progress Head outputs.
    """

    plan: Tensor
    chunk: Tensor
    progress: Progress


class RainModel(nn.Module):
    """TCE + PlanDiT + Progress Head over a frozen DINOv2.

    Args:
        config: A resolved :class:`ModelConfig` (views, action types, sizes set).
        stats: Normalisation statistics; identity when ``None`` (e.g. before a state dict load).
        encoder: A ``Dinov2Model``; random weights of ``config.encoder``'s architecture if None.
        text_features: CLIP features of the action-type words (``"clip"`` embedding only).
    """

    def __init__(
        self,
        config: ModelConfig,
        *,
        stats: NormStats | None = None,
        encoder: nn.Module | None = None,
        text_features: Tensor | None = None,
    ):
        super().__init__()
        config.check_resolved()
        self.config = config
        c = config
        enc = (
            encoder
            if encoder is not None
            else load_dinov2(replace(c.encoder, path=None, pretrained=False))
        )
        self.encoder = VisionEncoder(c.encoder, enc)
        feature_dim = c.encoder.hidden_size
        self.tce = TCE(
            len(c.views),
            feature_dim,
            c.hidden_size,
            num_heads=c.num_heads,
            head_dim=c.head_dim,
            mlp_ratio=c.mlp_ratio,
            tarln_hidden=c.tarln_hidden,
        )
        self.geometry = (
            TargetGeometry(len(c.views), c.hidden_size, c.keypoints) if c.target_geometry else None
        )
        self.target_token = nn.Linear(3, c.hidden_size) if c.privileged_target else None
        clip_dim = c.clip_dim if c.action_embedding == "clip" else None
        self.type_embedding = ActionTypeEmbedding(
            len(c.action_types), c.hidden_size, clip_dim=clip_dim, text_features=text_features
        )
        self.plan_dit = PlanDiT(
            c.hidden_size,
            state_dim=c.state_dim,
            action_dim=c.action_dim,
            plan_size=c.plan_size,
            chunk_size=c.chunk_size,
            num_blocks=c.num_blocks,
            num_heads=c.num_heads,
            head_dim=c.head_dim,
            mlp_ratio=c.mlp_ratio,
            time_conditioning=c.time_conditioning,
        )
        self.progress_head = ProgressHead(c.hidden_size, c.state_dim)
        self.normalizer = Normalizer(stats or NormStats.identity(c.state_dim, c.action_dim))

    @classmethod
    def build(cls, config: ModelConfig, stats: NormStats) -> RainModel:
        """A model for training: DINOv2 from ``encoder.path`` and CLIP features when asked."""
        text = None
        if config.action_embedding == "clip":
            text = clip_word_features(
                config.action_types, config.clip_path, expected_dim=config.clip_dim
            )
        return cls(config, stats=stats, encoder=load_dinov2(config.encoder), text_features=text)

    def trunk_parameters(self) -> list[nn.Parameter]:
        """Trainable parameters of stage 1: TCE (with its geometry tokens), action-type
        embedding, PlanDiT."""
        mods: list[nn.Module] = [self.tce, self.type_embedding, self.plan_dit]
        mods += [m for m in (self.geometry, self.target_token) if m is not None]
        return [p for m in mods for p in m.parameters()]

    def encode(self, images: Tensor, masks: Tensor, target: Tensor | None = None) -> Tensor:
        """Context phi (B, V*h*w, D), plus V geometry tokens and one target token when the
        config asks for them.

        Args:
            images: (B, V, 3, H, W) in [0, 1].
            masks: Target masks (B, V, H', W') in [0, 1] (area-resized binary masks).
            target: The true interaction point (B, 3), m (``privileged_target`` only).
        """
        b, v = images.shape[:2]
        grid = self.config.encoder.grid
        tokens = self.encoder(images.flatten(0, 1))
        tokens = tokens.view(b, v, tokens.shape[1], tokens.shape[2])
        context = self.tce(tokens, masks_to_grid(masks, grid))
        parts = [context]
        if self.geometry is not None:
            parts.append(self.geometry(context, masks, grid))
        if self.target_token is not None:
            if target is None:
                raise ConfigError("this model has model.privileged_target: pass the target's "
                                  "interaction point")  # fmt: skip
            point = self.normalizer.normalize("plan", target.float()).to(context.dtype)
            parts.append(self.target_token(point)[:, None])
        return torch.cat(parts, dim=1) if len(parts) > 1 else context

    def progress(self, context: Tensor, state: Tensor, action_type: Tensor) -> Progress:
        """Progress Head on the context, the normalised state (B, S) and action types (B,)."""
        return self.progress_head(context, self.type_embedding(action_type), state)

    @torch.no_grad()
    def predict_progress(
        self,
        images: Tensor,
        masks: Tensor,
        state: Tensor,
        action_type: Tensor,
        target: Tensor | None = None,
    ) -> Progress:
        """Progress Head only (no flow sampling) for raw inputs, cheap enough for every step."""
        context = self.encode(images, masks, target)
        return self.progress(context, self.normalizer.normalize("state", state.float()),
                             action_type)  # fmt: skip

    @torch.no_grad()
    def sample(
        self,
        context: Tensor,
        state: Tensor,
        action_type: Tensor,
        *,
        steps: int,
        generator: torch.Generator | None = None,
    ) -> tuple[Tensor, Tensor]:
        """Integrate the flow from noise (tau = 0) to data (tau = 1) with ``steps`` Euler steps.

        Args:
            context: TCE context (B, L, D).
            state: Normalised state (B, S).
            action_type: Indices (B,).
            steps: Euler steps.
            generator: Source of the initial noise.

        Returns:
            Normalised plan (B, N, 3) and actions (B, H, A).
        """
        c, b = self.config, context.shape[0]
        dev = context.device
        plan = torch.randn(b, c.plan_size, 3, device=dev, generator=generator)
        actions = torch.randn(b, c.chunk_size, c.action_dim, device=dev, generator=generator)
        plan, actions = plan.to(context.dtype), actions.to(context.dtype)
        kv = self.plan_dit.context_kv(context)
        e_c = self.type_embedding(action_type)
        dt = 1.0 / steps
        for i in range(steps):
            tau = torch.full((b,), i * dt, device=context.device)
            v_plan, v_act = self.plan_dit(
                plan, actions, tau, type_embedding=e_c, state=state, kv=kv
            )
            plan, actions = plan + dt * v_plan, actions + dt * v_act
        return plan, actions

    @torch.no_grad()
    def predict(
        self,
        images: Tensor,
        masks: Tensor,
        state: Tensor,
        action_type: Tensor,
        *,
        steps: int = 4,
        generator: torch.Generator | None = None,
        target: Tensor | None = None,
    ) -> Prediction:
        """Plan (metres), chunk (action units) and progress for raw inputs (see :meth:`encode`)."""
        context = self.encode(images, masks, target)
        state_n = self.normalizer.normalize("state", state.float())
        plan, actions = self.sample(context, state_n, action_type, steps=steps, generator=generator)
        return Prediction(
            plan=self.normalizer.unnormalize("plan", plan.float()),
            chunk=self.normalizer.unnormalize("action", actions.float()),
            progress=self.progress(context, state_n, action_type),
        )
