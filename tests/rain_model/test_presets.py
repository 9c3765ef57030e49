"""rain-s and rain-l have the paper's sizes (Table 1 trainable parameters, Table 3 widths)."""

from __future__ import annotations

import pytest
import torch

from rain_model import get_preset
from rain_model.modeling_rain import RainModel

#: Table 1 of the paper: trainable parameters (the frozen encoders excluded).
PAPER_TRAINABLE = {"rain-s": 0.17e9, "rain-l": 0.19e9}
#: Table 3: DINO token dim, CLIP token dim, hidden dim, DiT blocks, heads.
PAPER_TABLE3 = {"rain-s": (384, 512, 768, 12, 12), "rain-l": (1024, 768, 1024, 12, 12)}
#: The frozen encoders' sizes: DINOv2 ViT-S/14 22.1M, ViT-L/14 304M (CLIP text not built here).
DINOV2 = {"rain-s": 22.06e6, "rain-l": 304.4e6}


def _model(name: str) -> RainModel:
    cfg = get_preset(name).replace(model={"views": ("agentview", "wrist"),
                                          "action_types": ("grasp", "release", "close"),
                                          "state_dim": 8, "action_dim": 7})  # fmt: skip
    with torch.device("meta"):  # shapes only, no memory
        return RainModel(cfg.model)


@pytest.mark.parametrize("name", ["rain-s", "rain-l"])
def test_trainable_parameters_within_15_percent_of_table_1(name: str) -> None:
    m = _model(name)
    assert all(p.is_meta for p in m.parameters())
    total = sum(p.numel() for p in m.parameters())
    frozen = sum(p.numel() for p in m.encoder.parameters())
    trainable = total - frozen
    assert abs(trainable / PAPER_TRAINABLE[name] - 1) <= 0.15, (name, trainable)
    assert abs(frozen / DINOV2[name] - 1) <= 0.03, (name, frozen)  # the real DINOv2 architecture


@pytest.mark.parametrize("name", ["rain-s", "rain-l"])
def test_table_3_configuration(name: str) -> None:
    mc = get_preset(name).model
    dims = (mc.encoder.hidden_size, mc.clip_dim, mc.hidden_size, mc.num_blocks, mc.num_heads)
    assert dims == PAPER_TABLE3[name]
    assert mc.encoder.pretrained and (mc.encoder.patch_size, mc.encoder.image_size) == (14, 224)
