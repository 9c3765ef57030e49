"""RAIN losses: flow matching (Eq. 3), final-waypoint consistency (Eq. 4), progress (Eq. 6)."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor

from rain_model.progress_head import Progress


def flow_interpolate(x: Tensor, noise: Tensor, tau: Tensor) -> tuple[Tensor, Tensor]:
    """x^tau = tau x + (1 - tau) eps and the velocity target x - eps (Eq. 3).

    Args:
        x: Data (B, ...).
        noise: eps, same shape.
        tau: Flow time (B,).
    """
    t = tau.view(-1, *([1] * (x.dim() - 1)))
    return t * x + (1 - t) * noise, x - noise


def flow_matching_loss(
    v_plan: Tensor, v_actions: Tensor, t_plan: Tensor, t_actions: Tensor, action_valid: Tensor
) -> Tensor:
    """Mean squared velocity error over the plan and the non-padded actions.

    Args:
        v_plan, t_plan: Predicted and target plan velocity (B, N, 3).
        v_actions, t_actions: Predicted and target action velocity (B, H, A).
        action_valid: (B, H) 1 for real actions, 0 for padding past the episode end.
    """
    sq_plan = (v_plan.float() - t_plan).pow(2).sum()
    w = action_valid.float()[..., None]
    sq_act = ((v_actions.float() - t_actions).pow(2) * w).sum()
    count = t_plan.numel() + w.sum() * t_actions.shape[-1]
    return (sq_plan + sq_act) / count


def consistency_loss(final_waypoint: Tensor, group_key: Tensor, frame_index: Tensor) -> Tensor:
    """Eq. 4: sum_k SmoothL1(p_hat_{t_k,N} - p_hat_{t_K,N}) per group, averaged over groups.

    A group is the frames of the batch sharing ``group_key`` (episode, subtask, target, action
    type); its anchor t_K is the frame closest to completion, i.e. the latest one. Groups of a
    single frame contribute nothing; with none of two or more frames the loss is 0.

    Args:
        final_waypoint: Predicted last plan waypoint (B, 3).
        group_key: (B, G) integer key per frame.
        frame_index: (B,) episode-local frame index.
    """
    _, group = torch.unique(group_key, dim=0, return_inverse=True)
    total = final_waypoint.new_zeros(())
    n_groups = 0
    for g in torch.unique(group):
        members = (group == g).nonzero().squeeze(1)
        if members.numel() < 2:
            continue
        anchor = members[frame_index[members].argmax()]
        others = members[members != anchor]
        diff = final_waypoint[others].float() - final_waypoint[anchor].float()
        loss = F.smooth_l1_loss(diff, torch.zeros_like(diff), reduction="none").mean(-1).sum()
        total = total + loss
        n_groups += 1
    return total / max(n_groups, 1)


def progress_losses(
    pred: Progress, completion: Tensor, distance: Tensor, alignment: Tensor
) -> dict[str, Tensor]:
    """The three terms of Eq. 6, unweighted: SmoothL1 on S_dist and S_align, BCE on y."""
    return {
        "dist": F.smooth_l1_loss(pred.distance, distance.float()),
        "align": F.smooth_l1_loss(pred.alignment, alignment.float()),
        "comp": F.binary_cross_entropy_with_logits(pred.completion_logit, completion.float()),
    }
