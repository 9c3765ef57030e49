"""The label schema (names, shapes, flattening) and statistics in lerobot's format."""

from __future__ import annotations

import numpy as np
import pytest

from dataset_tools import schema
from dataset_tools.stats import aggregate, image_stats, numeric_stats
from rrs.core.errors import DatasetError


def test_frame_labels_are_the_design_table() -> None:
    feats = {f.name: f for f in schema.frame_label_features(7)}
    assert list(feats) == [
        "label.ee_pose", "label.subtask", "label.action_type", "label.target_id",
        "label.hand_state", "label.completion", "label.distance", "label.alignment",
        "label.plan", "label.action_chunk", "label.action_chunk_pad",
    ]  # fmt: skip
    assert feats["label.plan"].shape == (8, 3) and feats["label.action_chunk"].shape == (16, 7)
    assert {feats[k].dtype for k in ("label.subtask", "label.target_id", "label.hand_state")} == {
        "int64"
    }
    assert feats["label.action_chunk"].lerobot_info() == {
        "dtype": "float32",
        "shape": (112,),
        "names": None,
    }
    seg = schema.segmentation_feature("wrist", 48, 64)
    assert seg.lerobot_info() == {"dtype": "uint8", "shape": (48 * 64,), "names": None}
    assert schema.logical_shapes((seg,)) == {"label.segmentation.wrist": [48, 64]}
    rrs = {f.name for f in schema.rrs_label_features(7, 4)}
    assert {"label.rrs.valid", "label.rrs.plan", "label.rrs.action_chunk"} <= rrs


def test_flatten_round_trip_and_shape_check() -> None:
    plan = next(f for f in schema.frame_label_features(7) if f.name == schema.PLAN)
    values = np.random.default_rng(0).normal(size=(5, 8, 3))
    flat = schema.flatten(values, plan)
    assert flat.shape == (5, 24) and flat.dtype == np.float32
    np.testing.assert_array_equal(schema.unflatten(flat, plan.shape), values.astype(np.float32))
    with pytest.raises(DatasetError, match="label.plan"):
        schema.flatten(np.zeros((5, 7, 3)), plan)


def test_stats_match_numpy_and_aggregate_like_the_concatenation() -> None:
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(50, 3)), rng.normal(2.0, 3.0, size=(30, 3))
    s = numeric_stats(a)
    np.testing.assert_allclose(s["mean"], a.mean(0))
    np.testing.assert_allclose(s["std"], a.std(0))
    np.testing.assert_allclose(s["min"], a.min(0))
    assert s["count"].tolist() == [50] and "q50" in s
    both = aggregate([{"x": s}, {"x": numeric_stats(b)}])["x"]
    ab = np.vstack([a, b])
    np.testing.assert_allclose(both["mean"], ab.mean(0))
    np.testing.assert_allclose(both["std"], ab.std(0))
    np.testing.assert_allclose(both["max"], ab.max(0))
    scalar = numeric_stats(np.arange(4.0))
    assert scalar["mean"].shape == (1,)


def test_image_stats_are_per_channel_in_unit_range() -> None:
    img = np.zeros((4, 8, 8, 3), np.uint8)
    img[..., 0] = 255
    img[:, :4, :, 2] = 51
    s = image_stats(img)
    assert s["mean"].shape == (3, 1, 1)
    np.testing.assert_allclose(s["mean"].ravel(), [1.0, 0.0, 0.1])
    np.testing.assert_allclose(s["max"].ravel(), [1.0, 0.0, 0.2])
