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


def test_numeric_stats_and_aggregate_follow_lerobots_rules() -> None:
    """Same keys, shapes, moments and aggregation as lerobot's; quantiles exact, not binned."""
    from lerobot.datasets.compute_stats import aggregate_stats, get_feature_stats

    rng = np.random.default_rng(2)
    episodes = [rng.normal(size=(n, 4)).astype(np.float32) for n in (40, 1, 9)]
    ours = [numeric_stats(a) for a in episodes]
    for a, s in zip(episodes, ours, strict=True):
        ref = get_feature_stats(a, axis=0, keepdims=False)
        assert set(s) == set(ref)
        for key in ("min", "max", "mean", "std", "count"):
            np.testing.assert_allclose(s[key], ref[key], rtol=1e-5, atol=1e-6, err_msg=key)
        assert s["q10"].shape == np.shape(ref["q10"])
        expect = np.quantile(a.astype(np.float64), 0.1, axis=0) if len(a) > 1 else a[0]
        np.testing.assert_allclose(s["q10"], expect, rtol=1e-12)
    scalar, ref1 = numeric_stats(np.arange(5.0)), get_feature_stats(np.arange(5.0), axis=0,
                                                                   keepdims=True)  # fmt: skip
    assert {k: v.shape for k, v in scalar.items()} == {k: np.shape(v) for k, v in ref1.items()}
    mine = aggregate([{"x": s} for s in ours])["x"]
    theirs = aggregate_stats([{"x": s} for s in ours])["x"]
    assert set(mine) == set(theirs)
    for key, value in theirs.items():
        np.testing.assert_allclose(mine[key], value, rtol=1e-12, err_msg=key)


def test_data_file_schema_is_lerobots() -> None:
    """The Arrow schema (HF metadata included) of every dtype and rank the writers use."""
    from lerobot.datasets.utils import get_hf_features_from_features

    from dataset_tools.arrow_schema import arrow_schema

    features = {
        "observation.state": {"dtype": "float32", "shape": [7], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "label.valid": {"dtype": "bool", "shape": [1], "names": None},
        "label.plan": {"dtype": "float32", "shape": [8, 3], "names": None},
        "label.cube": {"dtype": "uint8", "shape": [2, 4, 4], "names": None},
        "observation.images.front": {"dtype": "video", "shape": [64, 64, 3], "names": None},
        "observation.images.still": {"dtype": "image", "shape": [64, 64, 3], "names": None},
    }
    ref = get_hf_features_from_features(
        {k: {**v, "shape": tuple(v["shape"])} for k, v in features.items()}
    ).arrow_schema
    ours = arrow_schema(features)
    assert ours.equals(ref, check_metadata=True)
    # scalars, vectors and images only: the schema pyarrow builds without datasets
    plain = {f"{kind}.{d}": {"dtype": d, "shape": [n], "names": None}
             for d in ("bool", "int16", "int64", "uint8", "uint16", "float32", "float64", "string")
             for kind, n in (("scalar", 1), ("vector", 5))}  # fmt: skip
    plain["observation.images.still"] = features["observation.images.still"]
    plain["observation.images.front"] = features["observation.images.front"]
    ref = get_hf_features_from_features(
        {k: {**v, "shape": tuple(v["shape"])} for k, v in plain.items()}
    ).arrow_schema
    assert arrow_schema(plain).equals(ref, check_metadata=True)
    with pytest.raises(DatasetError, match="label.big"):
        arrow_schema({"label.big": {"dtype": "float32", "shape": [1] * 6}})
