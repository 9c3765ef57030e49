"""The dataset adapter over a real LeRobot dataset, and the subtask-group sampler."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import torch
from dataset_factory import CENTRES, A, H, N

from dataset_tools.rain_meta import read_rain_meta, write_rain_meta
from rain_model.data import RainDataset
from rain_model.sampler import GroupBatchSampler
from rrs.core.errors import DatasetError


@pytest.fixture(scope="module")
def ds(rain_dataset):
    return RainDataset(rain_dataset, image_size=32, rrs_probability=0.0)


def test_sample_layout_and_masks(ds):
    item = ds[0]
    assert ds.views == ("agentview", "wrist")
    assert item["images"].shape == (2, 3, 32, 32)
    assert item["chunk"].shape == (H, A) and item["plan"].shape == (N, 3)
    # subtask 0 targets the cube (id 1): its 6x6 square in the agentview map, nothing else
    mask = item["masks"][0]
    r, c = CENTRES[1]
    assert mask.sum().item() == 36 and mask[r - 3 : r + 3, c - 3 : c + 3].all()
    assert item["masks"][1].sum().item() == 0  # the wrist view has no segmentation
    raw = ds.lerobot[0]
    torch.testing.assert_close(item["plan"].reshape(-1), raw["label.plan"])
    assert int(item["target_id"]) == 1 and int(item["action_type"]) == 0


def test_padding_flags_at_the_episode_end(ds):
    last = ds[15]  # frame 15 of a 16-frame episode: 15 of its 16 chunk steps are padding
    assert last["chunk_pad"].sum().item() == 15
    torch.testing.assert_close(last["chunk"][1:], last["chunk"][:1].expand(15, A))


def test_retarget_sets_are_served_when_valid(rain_dataset):
    rrs = RainDataset(rain_dataset, image_size=32, rrs_probability=1.0)
    first, second = rrs[(2, 7)], rrs[(10, 7)]  # subtask 0 has a valid slot, subtask 1 none
    raw = rrs.lerobot[2]
    assert int(first["target_id"]) == 3 and first["completion"].item() == 0.0
    torch.testing.assert_close(first["plan"].reshape(-1), raw["label.rrs.plan"][: N * 3])
    r, c = CENTRES[3]
    assert first["masks"][0][r - 3 : r + 3, c - 3 : c + 3].all()
    assert first["chunk_pad"].sum().item() == 0
    assert int(second["target_id"]) == 2  # original labels
    # the draw is a function of the sample seed
    half = RainDataset(rain_dataset, image_size=32, rrs_probability=0.5)
    draws = [int(half[(2, s)]["target_id"]) for s in range(40)]
    assert draws == [int(half[(2, s)]["target_id"]) for s in range(40)]
    assert set(draws) == {1, 3}


def test_dataset_without_retarget_labels(small_dataset):
    plain = RainDataset(small_dataset, image_size=16, rrs_probability=1.0)
    assert not plain.has_rrs
    item = plain[(1, 3)]
    assert int(item["target_id"]) == 1 and item["images"].shape == (2, 3, 16, 16)


def test_missing_view_and_non_dataset_errors(rain_dataset, tmp_path):
    with pytest.raises(DatasetError, match="top"):
        RainDataset(rain_dataset, views=("top",), image_size=32)
    with pytest.raises(DatasetError, match="not a LeRobot dataset"):
        RainDataset(tmp_path, image_size=32)


def test_sampler_groups_share_a_subtask_and_replay(ds):
    groups = ds.subtask_groups()
    assert sorted(len(g) for g in groups) == [8, 8, 8, 8]
    kw = dict(groups_per_batch=3, frames_per_group=4, seed=5, num_steps=4)
    sampler = GroupBatchSampler(groups, **kw)
    batches = list(sampler)
    for batch in batches:
        for g in range(3):
            idx = [i for i, _ in batch[4 * g : 4 * g + 4]]
            assert len({(ds.episode[i], ds.subtask[i]) for i in idx}) == 1
            assert len(set(idx)) == 4  # K <= group size: no repeats
    resumed = list(GroupBatchSampler(groups, **{**kw, "num_steps": 2}, start_step=2))
    assert resumed == batches[2:]
    other_rank = list(GroupBatchSampler(groups, **kw, rank=1))
    assert other_rank != batches
    assert np.all([len(b) == 12 for b in batches])


def test_logical_shapes_must_match_the_metadata(small_dataset, tmp_path):
    root = tmp_path / "copy"
    shutil.copytree(small_dataset, root)
    meta = read_rain_meta(root)
    meta.shapes["label.action_chunk"] = [8, 14]  # same count, wrong logical shape
    write_rain_meta(root, meta)
    with pytest.raises(DatasetError, match="label.action_chunk"):
        RainDataset(root, image_size=32)


def test_decoded_frame_cache_serves_the_same_samples(rain_dataset):
    plain = RainDataset(rain_dataset, image_size=16)
    cached = RainDataset(rain_dataset, image_size=16, cache_frames=2)
    for i in (0, 1, 2, 0, 1):  # 0 and 1 are cached, 2 is over the bound
        a, b = plain[i], cached[i]
        assert a.keys() == b.keys()
        for k in a:
            torch.testing.assert_close(b[k], a[k], atol=1e-6, rtol=0, msg=k)
    assert sorted(cached._cache) == [0, 1]
    assert all(v.dtype == torch.uint8 for k, v in cached._cache[0].items()
               if k.startswith("observation.images."))  # fmt: skip
