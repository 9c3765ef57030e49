"""Segmentation storage (flat uint8 parquet feature), its reader, per-id statistics, sentinel."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from dataset_tools import schema
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import DatasetWriter, open_dataset
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, write_rain_meta
from dataset_tools.segmentation import (
    iter_id_maps,
    map_shape,
    read_segmentation,
    segmentation_views,
)
from dataset_tools.stats import aggregate, coverage, id_map_stats
from rrs.augment.features import VALID, augment_features, empty_slots
from rrs.core.errors import DatasetError

H, W = 6, 10


def _maps(rng: np.random.Generator, frames: int) -> np.ndarray:
    maps = np.zeros((frames, H, W), np.uint8)
    for t in range(frames):
        r, c = rng.integers(1, H - 1), rng.integers(0, W - 3)  # row 0 is for id 200
        maps[t, r : r + 2, c : c + 3] = 3
        maps[t, 0, : t % W] = 200
    return maps


def test_coverage_statistics_per_id_aggregate_like_the_concatenation() -> None:
    rng = np.random.default_rng(0)
    a, b = _maps(rng, 7), _maps(rng, 4)
    sa, sb = id_map_stats(a), id_map_stats(b)
    assert sa["mean"].shape == (256,) and sa["count"].tolist() == [7]
    assert {"min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99"} == set(sa)
    np.testing.assert_allclose(sa["mean"][3], 6 / (H * W))  # a 2 x 3 block every frame
    np.testing.assert_allclose(sa["max"][200], 6 / (H * W))  # row 0 holds up to 6 pixels
    np.testing.assert_allclose(coverage(a).sum(axis=1), 1.0)
    both = aggregate([{"s": sa}, {"s": sb}])["s"]  # lerobot's aggregate_stats
    cov = coverage(np.concatenate([a, b]))
    np.testing.assert_allclose(both["mean"], cov.mean(0), atol=1e-12)
    np.testing.assert_allclose(both["std"], cov.std(0), atol=1e-12)
    np.testing.assert_allclose(both["min"], cov.min(0))
    assert both["count"].tolist() == [11]


def test_object_mask_bits_give_per_object_coverage() -> None:
    masks = np.zeros((2, H, W), np.uint16)
    masks[:, :3] |= 1 << 0  # object 1: half the frame
    masks[1, :, :5] |= 1 << 4  # object 5 overlaps it, frame 1 only
    s = id_map_stats(masks, bitmask=True)
    assert s["mean"].shape == (schema.OBJECT_MASK_BITS,)
    np.testing.assert_allclose(s["mean"][[0, 4]], [0.5, 0.25])
    np.testing.assert_allclose(s["max"][4], 0.5)


def test_flatten_refuses_ids_that_do_not_fit_uint8() -> None:
    seg = schema.segmentation_feature("cam", H, W)
    assert schema.flatten(np.full((2, H, W), 255), seg).dtype == np.uint8
    with pytest.raises(DatasetError, match="label.segmentation.cam.*do not fit uint8"):
        schema.flatten(np.full((2, H, W), 256), seg)


def test_empty_slots_hold_the_sentinel_in_every_field() -> None:
    slots = empty_slots(3, augment_features(7, 4))
    for name, values in slots.items():
        want = 0 if name == VALID else schema.EMPTY_SLOT
        assert np.all(values == want) and np.isfinite(values).all(), name


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, np.ndarray]:
    """Two episodes (5 and 3 frames) with a 6 x 10 camera and its segmentation."""
    rng = np.random.default_rng(1)
    maps = _maps(rng, 8)
    seg = schema.segmentation_feature("cam", H, W)
    feats = {
        "observation.images.cam": {
            "dtype": "image",
            "shape": (H, W, 3),
            "names": ["height", "width", "channels"],
        },
        "observation.state": {"dtype": "float32", "shape": (2,), "names": None},
        "action": {"dtype": "float32", "shape": (2,), "names": None},
    }
    root = tmp_path_factory.mktemp("seg") / "tiny"
    with DatasetWriter(root, fps=10, features=feats, id_maps=(seg,)) as w:
        for a, b in ((0, 5), (5, 8)):
            w.add_episode(
                (
                    {
                        "observation.images.cam": np.zeros((H, W, 3), np.uint8),
                        "observation.state": np.zeros(2, np.float32),
                        "action": np.zeros(2, np.float32),
                        seg.name: maps[t],
                    }
                    for t in range(a, b)
                ),
                "task",
            )
        write_rain_meta(w.root, RainMeta(shapes=schema.logical_shapes((seg,))))
    return root, maps


def test_writer_stores_a_flat_uint8_feature_and_the_reader_round_trips(tiny) -> None:
    root, maps = tiny
    info = read_lerobot_info(root).features["label.segmentation.cam"]
    assert info.dtype == "uint8" and info.shape == (H * W,)
    np.testing.assert_array_equal(read_segmentation(root, "cam"), maps)
    np.testing.assert_array_equal(read_segmentation(root, "cam", start=4, stop=7), maps[4:7])
    ds = open_dataset(root)
    assert segmentation_views(ds.meta.features) == ["cam"]
    item = ds[6]["label.segmentation.cam"].numpy()
    np.testing.assert_array_equal(item.reshape(H, W), maps[6])
    stats = ds.meta.stats["label.segmentation.cam"]
    np.testing.assert_allclose(stats["mean"], coverage(maps).mean(0), atol=1e-12)
    assert stats["count"].tolist() == [8]
    with pytest.raises(DatasetError, match="rows 6..9"):
        read_segmentation(root, "cam", start=6, stop=9)


def test_streamed_blocks_are_the_rows_in_order_across_read_batches(tiny) -> None:
    root, maps = tiny
    name = "label.segmentation.cam"
    blocks = list(iter_id_maps(root, [name], [1, 4, 3], batch_rows=2))
    assert [b[0].shape for b in blocks] == [(1, H, W), (4, H, W), (3, H, W)]
    np.testing.assert_array_equal(np.concatenate([b[0] for b in blocks]), maps)
    with pytest.raises(DatasetError, match="ends 2 rows before"):
        list(iter_id_maps(root, [name], [5, 5]))


def test_no_policy_takes_segmentation_as_an_input(tiny) -> None:
    from lerobot.datasets.utils import dataset_to_policy_features

    root, _ = tiny
    policy = dataset_to_policy_features(open_dataset(root).meta.features)
    assert set(policy) == {"observation.images.cam", "observation.state", "action"}


def test_shape_falls_back_to_the_camera_without_meta_rain(tiny, tmp_path: Path) -> None:
    root, maps = tiny
    bare = tmp_path / "bare"
    shutil.copytree(root, bare)
    shutil.rmtree(bare / RAIN_DIR)
    assert map_shape(bare, "label.segmentation.cam") == (H, W)
    np.testing.assert_array_equal(read_segmentation(bare, "cam"), maps)
    with pytest.raises(DatasetError, match="no feature label.segmentation.other"):
        read_segmentation(bare, "other")
