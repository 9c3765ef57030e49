"""A camera that moves with the hand is RGB only unless a tracker can follow it, and the
policy reads no mask for a view it was trained without: in training, and at deployment
whatever the caller passes."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from annotators.mask_stage import moving_views
from rain_model.configuration_rain import ModelConfig
from rrs.core.errors import ConfigError


def test_moving_views_come_from_the_mount_or_else_the_name() -> None:
    cams = {"agentview": {"mount": "base"}, "wrist": {"mount": "panda_hand_tcp"},
            "left_hand_cam": {"mount": "base"}}  # a recorded mount wins over the name
    assert moving_views(["agentview", "wrist", "left_hand_cam"], cams) == {"wrist"}
    assert moving_views(["front", "wrist", "gripper_cam", "top"], {}) == {"wrist", "gripper_cam"}


def test_mask_views_must_be_views() -> None:
    with pytest.raises(ConfigError, match=r"mask_views=\('top',\) names views"):
        ModelConfig(views=("front", "wrist"), mask_views=("top",))


def test_the_policy_gives_an_rgb_only_view_an_empty_mask() -> None:
    from rain_model.modeling_rain import RainModel
    from rain_model.policy import RainPolicy
    from rain_model.presets import get_preset

    cfg = get_preset("rain-tiny").replace(model={
        "views": ("front", "wrist"), "mask_views": ("front",), "action_types": ("grasp",),
        "state_dim": 6, "action_dim": 6})  # fmt: skip
    policy = RainPolicy(RainModel(cfg.model), cfg)
    size = cfg.model.encoder.image_size
    obs = {"observation.state": np.zeros(6, np.float32),
           "observation.images.front": np.zeros((32, 32, 3), np.uint8),
           "observation.images.wrist": np.zeros((32, 32, 3), np.uint8)}  # fmt: skip
    full = np.ones((32, 32), np.float32)
    _, grids, _ = policy._inputs(obs, {"front": full, "wrist": full})
    assert grids.shape == (1, 2, size, size)
    assert torch.all(grids[0, 0] == 1) and torch.all(grids[0, 1] == 0)
    every = RainPolicy(RainModel(cfg.model), cfg.replace(model={"mask_views": None}))
    assert torch.all(every._inputs(obs, {"front": full, "wrist": full})[1] == 1)
