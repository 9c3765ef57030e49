"""The two training objectives as modules, so DistributedDataParallel can wrap each stage.

Stage 1 (``"plandit"``): lambda_fm L_fm + lambda_cons L_cons through TCE, the action-type
embedding and PlanDiT. Stage 2 (``"progress"``): lambda_dist L_dist + lambda_align L_align +
lambda_comp L_comp through the Progress Head alone; the context is computed without gradient.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from rain_model.augment import random_shift
from rain_model.configuration_rain import TrainConfig
from rain_model.losses import (
    consistency_loss,
    flow_interpolate,
    flow_matching_loss,
    progress_losses,
)
from rain_model.modeling_rain import RainModel

STAGES = ("plandit", "progress")


class RainObjective(nn.Module):
    """``forward(batch) -> {"loss": total, <term>: value, ...}`` for one stage.

    Args:
        model: The network.
        train: Loss weights.
        stage: ``"plandit"`` or ``"progress"``.
    """

    def __init__(self, model: RainModel, train: TrainConfig, stage: str):
        super().__init__()
        self.model, self.train_cfg, self.stage = model, train, stage

    def forward(
        self, batch: dict[str, Tensor], generator: torch.Generator | None = None
    ) -> dict[str, Tensor]:
        """Losses of one batch (keys as ``RainDataset`` items, batched).

        Args:
            batch: The collated batch.
            generator: Source of the image shifts, flow times and noise.
        """
        if self.train_cfg.image_shift:
            images, masks = random_shift(batch["images"], batch["masks"],
                                         self.train_cfg.image_shift, generator)  # fmt: skip
            batch = {**batch, "images": images, "masks": masks}
        if self.stage == "plandit":
            return self._plandit(batch, generator)
        return self._progress(batch)

    def _plandit(
        self, batch: dict[str, Tensor], generator: torch.Generator | None
    ) -> dict[str, Tensor]:
        m, w = self.model, self.train_cfg
        context = m.encode(batch["images"], batch["masks"], _target(m, batch))
        state = m.normalizer.normalize("state", batch["state"])
        plan = m.normalizer.normalize("plan", batch["plan"])
        actions = m.normalizer.normalize("action", batch["chunk"])
        b = plan.shape[0]
        dev = plan.device
        tau = torch.rand(b, device=dev, generator=generator)
        eps_plan = torch.randn(plan.shape, device=dev, generator=generator)
        eps_act = torch.randn(actions.shape, device=dev, generator=generator)
        plan_t, target_plan = flow_interpolate(plan, eps_plan, tau)
        act_t, target_act = flow_interpolate(actions, eps_act, tau)
        v_plan, v_act = m.plan_dit(
            plan_t.to(context.dtype),
            act_t.to(context.dtype),
            tau,
            type_embedding=m.type_embedding(batch["action_type"]),
            state=state,
            kv=m.plan_dit.context_kv(context),
        )
        fm = flow_matching_loss(v_plan, v_act, target_plan, target_act, 1 - batch["chunk_pad"])
        # one-step estimate of the clean plan: x = x^tau + (1 - tau) v
        plan_hat = plan_t + (1 - tau).view(-1, 1, 1) * v_plan.float()
        cons = consistency_loss(plan_hat[:, -1], batch["group_key"], batch["frame_index"])
        return {"loss": w.lambda_fm * fm + w.lambda_cons * cons, "fm": fm, "cons": cons}

    def _progress(self, batch: dict[str, Tensor]) -> dict[str, Tensor]:
        m, w = self.model, self.train_cfg
        with torch.no_grad():
            context = m.encode(batch["images"], batch["masks"], _target(m, batch))
            e_c = m.type_embedding(batch["action_type"])
            state = m.normalizer.normalize("state", batch["state"])
        pred = m.progress_head(context, e_c, state)
        terms = progress_losses(pred, batch["completion"], batch["distance"], batch["alignment"])
        total = (
            w.lambda_dist * terms["dist"]
            + w.lambda_align * terms["align"]
            + w.lambda_comp * terms["comp"]
        )
        return {"loss": total, **terms}


def _target(model: RainModel, batch: dict[str, Tensor]) -> Tensor | None:
    """The privileged input of a ``privileged_target`` model: the plan label's last waypoint
    (the interaction point, m; a retarget label set's own)."""
    return batch["plan"][:, -1] if model.config.privileged_target else None
