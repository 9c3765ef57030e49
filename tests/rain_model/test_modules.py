"""TarLN, TCE and PlanDiT invariants, and the losses against their equations."""

from __future__ import annotations

import math

import pytest
import torch
import torch.nn.functional as F

from rain_model.losses import (
    consistency_loss,
    flow_interpolate,
    flow_matching_loss,
    progress_losses,
)
from rain_model.plan_dit import PlanDiT, asymmetric_mask
from rain_model.progress_head import Progress
from rain_model.tce import TCE, TarLN, masks_to_grid

D, N, H, A, S = 32, 8, 16, 7, 8


def _randomise(module: torch.nn.Module, seed: int = 0) -> None:
    """Generic weights (the zero-initialised adaLN gates would hide every interaction)."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in module.parameters():
            p.copy_(torch.randn(p.shape, generator=g) * 0.3)


def test_tarln_with_zero_modulation_is_layer_norm():
    tarln = TarLN(16, 8)
    last = tarln.spatial_mlp[-1]
    torch.nn.init.zeros_(last.weight)
    torch.nn.init.zeros_(last.bias)
    f = torch.randn(2, 9, 16)
    m = (torch.rand(2, 3, 3) > 0.5).float()
    torch.testing.assert_close(tarln(f, m), F.layer_norm(f, (16,)), rtol=0, atol=1e-6)


def test_tarln_modulates_pixelwise():
    tarln = TarLN(16, 8)
    f = torch.randn(1, 16, 16)
    m = torch.zeros(1, 4, 4)
    m2 = m.clone()
    m2[0, 0, 0] = 1.0  # one cell of the target: a 3x3 conv reaches its 8 neighbours only
    diff = (tarln(f, m) - tarln(f, m2)).abs().sum(-1).view(4, 4)
    assert diff[0, 0] > 0 and diff[1, 1] > 0
    assert torch.all(diff[2:, :] == 0) and torch.all(diff[:, 2:] == 0)


def test_masks_are_resized_to_coverage_fractions():
    masks = torch.zeros(1, 1, 8, 8)
    masks[0, 0, :4, :2] = 1  # half of the top-left 4x4 cell
    grid = masks_to_grid(masks, 2)
    torch.testing.assert_close(grid[0, 0], torch.tensor([[0.5, 0.0], [0.0, 0.0]]))


def test_a_mask_change_changes_the_tce_context():
    torch.manual_seed(0)
    tce = TCE(2, 24, D, num_heads=4, head_dim=8, mlp_ratio=2.0, tarln_hidden=8)
    feats = torch.randn(1, 2, 16, 24)
    masks = torch.zeros(1, 2, 4, 4)
    moved = masks.clone()
    masks[0, 0, 0, 0] = 1.0
    moved[0, 0, 3, 3] = 1.0
    a, b = tce(feats, masks), tce(feats, moved)
    assert a.shape == (1, 32, D)
    assert (a - b).abs().max() > 1e-3
    # the change in view 0's mask reaches view 1's tokens through the cross-view block
    assert (a[:, 16:] - b[:, 16:]).abs().max() > 1e-4


def test_three_views_each_query_the_other_two():
    torch.manual_seed(0)
    tce = TCE(3, 24, D, num_heads=4, head_dim=8, mlp_ratio=2.0, tarln_hidden=8)
    feats, masks = torch.randn(1, 3, 16, 24), torch.zeros(1, 3, 4, 4)
    moved = masks.clone()
    moved[0, 2, 1, 1] = 1.0  # only the third view's mask changes
    a, b = tce(feats, masks), tce(feats, moved)
    for v in range(3):
        assert (a[:, 16 * v : 16 * (v + 1)] - b[:, 16 * v : 16 * (v + 1)]).abs().max() > 1e-4


def _dit() -> PlanDiT:
    dit = PlanDiT(
        D,
        state_dim=S,
        action_dim=A,
        plan_size=N,
        chunk_size=H,
        num_blocks=2,
        num_heads=4,
        head_dim=8,
        mlp_ratio=2.0,
    )
    _randomise(dit)
    return dit


def _inputs(seed: int = 1):
    g = torch.Generator().manual_seed(seed)
    kv_source = torch.randn(2, 12, D, generator=g)
    return (
        torch.randn(2, N, 3, generator=g),
        torch.randn(2, H, A, generator=g),
        torch.rand(2, generator=g),
        torch.randn(2, D, generator=g),
        torch.randn(2, S, generator=g),
        kv_source,
    )


def test_asymmetric_mask_layout():
    m = asymmetric_mask(N, H)
    assert m.shape == (2 + N + H, 2 + N + H)
    assert not m[: 2 + N, 2 + N :].any()  # condition and plan rows never see actions
    assert m[2 + N :].all() and m[:, : 2 + N].all()


@torch.no_grad()
def test_action_tokens_cannot_reach_the_plan():
    dit = _dit()
    plan, actions, tau, e_c, state, ctx = _inputs()
    kv = dit.context_kv(ctx)
    v_plan, v_act = dit(plan, actions, tau, type_embedding=e_c, state=state, kv=kv)
    other = torch.randn_like(actions) * 3
    v_plan2, v_act2 = dit(plan, other, tau, type_embedding=e_c, state=state, kv=kv)
    torch.testing.assert_close(v_plan2, v_plan, rtol=0, atol=1e-6)
    assert (v_act2 - v_act).abs().max() > 1e-2


@torch.no_grad()
def test_the_plan_steers_the_actions():
    dit = _dit()
    plan, actions, tau, e_c, state, ctx = _inputs()
    kv = dit.context_kv(ctx)
    _, v_act = dit(plan, actions, tau, type_embedding=e_c, state=state, kv=kv)
    _, v_act2 = dit(plan + 1.0, actions, tau, type_embedding=e_c, state=state, kv=kv)
    assert (v_act2 - v_act).abs().max() > 1e-2


def test_flow_interpolation_matches_eq3():
    x, eps = torch.randn(3, 4, 2), torch.randn(3, 4, 2)
    tau = torch.tensor([0.0, 0.25, 1.0])
    xt, target = flow_interpolate(x, eps, tau)
    torch.testing.assert_close(xt[0], eps[0])
    torch.testing.assert_close(xt[1], 0.25 * x[1] + 0.75 * eps[1])
    torch.testing.assert_close(xt[2], x[2])
    torch.testing.assert_close(target, x - eps)


def test_flow_matching_loss_ignores_padded_actions():
    vp, tp = torch.zeros(1, 2, 3), torch.ones(1, 2, 3)  # 6 plan errors of 1
    va, ta = torch.zeros(1, 2, 1), torch.tensor([[[2.0], [100.0]]])
    valid = torch.tensor([[1.0, 0.0]])  # the 100 is padding
    assert flow_matching_loss(vp, va, tp, ta, valid).item() == pytest.approx((6 + 4) / 7)


def test_consistency_loss_matches_eq4():
    p = torch.tensor([[0.0, 0, 0], [1.0, 0, 0], [3.0, 0, 0], [5.0, 5, 5]])
    key = torch.tensor([[0, 0], [0, 0], [0, 0], [1, 0]])  # last frame is a group of its own
    frame = torch.tensor([1, 2, 7, 3])  # frame 7 is closest to completion: anchor
    # SmoothL1 per coordinate (beta 1): |d| - 0.5 for |d| >= 1, 0.5 d^2 below; mean over xyz
    expected = ((3 - 0.5) / 3 + (2 - 0.5) / 3) / 1
    assert consistency_loss(p, key, frame).item() == pytest.approx(expected)
    assert consistency_loss(p[3:], key[3:], frame[3:]).item() == 0.0


def test_progress_losses_match_eq6_terms():
    pred = Progress(
        completion_logit=torch.tensor([0.0, 2.0]),
        distance=torch.tensor([0.5, 0.1]),
        alignment=torch.tensor([1.0, 0.2]),
    )
    terms = progress_losses(
        pred, torch.tensor([1.0, 0.0]), torch.tensor([0.5, 0.3]), torch.tensor([0.0, 0.2])
    )
    bce = (math.log(2) + (2 + math.log1p(math.exp(-2)))) / 2
    assert terms["comp"].item() == pytest.approx(bce, rel=1e-5)
    assert terms["dist"].item() == pytest.approx((0 + 0.5 * 0.2**2) / 2)
    assert terms["align"].item() == pytest.approx((0.5 + 0) / 2)
