"""Target geometry tokens: mask moments and spatial softmax against their equations."""

from __future__ import annotations

import math

import pytest
import torch
import torch.nn.functional as F

from rain_model import get_preset
from rain_model.configuration_rain import RainConfig
from rain_model.modeling_rain import RainModel
from rain_model.request import TrainRequest
from rain_model.target_geometry import TargetGeometry, mask_moments, spatial_softmax


def _rect(h: int, w: int, rows: slice, cols: slice) -> torch.Tensor:
    m = torch.zeros(1, 1, h, w)
    m[..., rows, cols] = 1.0
    return m


def test_moments_of_a_rectangle_are_its_centre_extent_and_area():
    """Rows 4..11, columns 10..21 of 32 x 32: pixel centres u = (i + 0.5) / 32 * 2 - 1."""
    present, area, cx, cy, sx, sy, corr = mask_moments(_rect(32, 32, slice(4, 12), slice(10, 22)))[
        0, 0].tolist()  # fmt: skip
    pitch = 2 / 32
    assert present == 1.0 and area == pytest.approx(math.sqrt(8 * 12 / 32**2))
    assert cx == pytest.approx((16.0 / 32) * 2 - 1, abs=1e-6)  # mean column 15.5
    assert cy == pytest.approx((8.0 / 32) * 2 - 1, abs=1e-6)  # mean row 7.5
    # a run of n pixel centres spaced p apart has variance (n^2 - 1) p^2 / 12
    assert sx == pytest.approx(math.sqrt((12**2 - 1) / 12) * pitch, rel=1e-5)
    assert sy == pytest.approx(math.sqrt((8**2 - 1) / 12) * pitch, rel=1e-5)
    assert corr == pytest.approx(0.0, abs=1e-5)


def test_an_empty_mask_gives_zeros_and_diagonals_give_correlation_one():
    assert mask_moments(torch.zeros(2, 3, 16, 16)).abs().max() == 0
    eye = torch.eye(16)[None, None]
    assert mask_moments(eye)[0, 0, 6].item() == pytest.approx(1.0, abs=1e-4)
    assert mask_moments(eye.flip(-1))[0, 0, 6].item() == pytest.approx(-1.0, abs=1e-4)


def test_the_area_resized_mask_keeps_the_centroid_to_a_fraction_of_a_pixel():
    """Masks reach the model area-resized to the encoder's input (rain-tiny: 32 px). Their
    centroid stays within half a 32-px pixel (1/32 in [-1, 1] units) of the full-resolution
    one, a 16th of a cell of the 4 x 4 grid that TarLN sees."""
    for rows, cols in ((slice(21, 28), slice(37, 42)), (slice(3, 4), slice(60, 63)),
                       (slice(40, 55), slice(9, 31))):  # fmt: skip
        full = _rect(64, 64, rows, cols)
        small = F.interpolate(full, size=(32, 32), mode="area")
        err = (mask_moments(small)[..., 2:4] - mask_moments(full)[..., 2:4]).abs().max()
        assert err <= 1 / 32, (rows, cols, err)


def test_spatial_softmax_of_a_peaked_channel_is_its_cell_centre():
    logits = torch.zeros(1, 1, 16, 2)
    logits[0, 0, 1 * 4 + 3, 0] = 50.0  # channel 0: row 1, column 3 of a 4 x 4 grid
    xy = spatial_softmax(logits, grid=4)[0, 0]
    assert xy[:2].tolist() == pytest.approx([0.75, -0.25], abs=1e-6)  # (3.5, 1.5) / 4 * 2 - 1
    assert xy[2:].tolist() == pytest.approx([0.0, 0.0], abs=1e-6)  # uniform: the grid's centre


def test_each_view_token_reads_its_own_mask():
    torch.manual_seed(0)
    geo = TargetGeometry(num_views=2, dim=16, keypoints=0)
    context = torch.randn(1, 2 * 16, 16)
    masks = torch.cat([_rect(32, 32, slice(4, 10), slice(4, 10)),
                       _rect(32, 32, slice(20, 26), slice(8, 12))], dim=1)  # fmt: skip
    moved = masks.clone()
    moved[0, 0] = torch.roll(masks[0, 0], shifts=3, dims=1)
    a, b = geo(context, masks, 4), geo(context, moved, 4)
    assert a.shape == (1, 2, 16)
    assert (a[0, 0] - b[0, 0]).abs().max() > 1e-3 and torch.equal(a[0, 1], b[0, 1])


def test_the_model_appends_one_token_per_view_and_the_option_round_trips():
    cfg = get_preset("rain-tiny").replace(model={"views": ("agentview", "wrist"),
                                                 "action_types": ("grasp", "release"),
                                                 "state_dim": 8, "action_dim": 7})  # fmt: skip
    images, masks = torch.rand(2, 2, 3, 32, 32), (torch.rand(2, 2, 32, 32) > 0.8).float()
    plain = RainModel(cfg.replace(model={"target_geometry": False}).model).encode(images, masks)
    geo_cfg = cfg.replace(model={"target_geometry": True})
    with_geo = RainModel(geo_cfg.model)
    assert with_geo.encode(images, masks).shape == (2, plain.shape[1] + 2, plain.shape[2])
    trunk = {id(p) for p in with_geo.trunk_parameters()}
    assert all(id(p) in trunk for p in with_geo.geometry.parameters())  # type: ignore[union-attr]
    assert RainConfig.from_dict(geo_cfg.to_dict()).model.target_geometry
    assert get_preset("rain-tiny").model.target_geometry  # the CPU preset's default
    assert not get_preset("rain-s").model.target_geometry  # the paper's sizes keep its TCE
    old = cfg.to_dict()
    del old["model"]["target_geometry"], old["model"]["keypoints"]  # a checkpoint from before
    assert not RainConfig.from_dict(old).model.target_geometry
    assert TrainRequest("d", "o", preset="rain-tiny", target_geometry=True).to_config(
        ).model.target_geometry  # fmt: skip
