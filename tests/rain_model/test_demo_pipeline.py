"""The product pipeline end to end: demo data -> annotate -> augment -> RAIN samples -> fit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from dataset_tools.lerobot_io import open_dataset
from dataset_tools.segmentation import read_segmentation


def test_retarget_samples_carry_the_label_set_of_the_augmented_dataset(augmented: Path) -> None:
    from rain_model.data import RainDataset

    raw = open_dataset(augmented)
    ds = RainDataset(raw, image_size=32, rrs_probability=1.0)
    valid = np.asarray(raw.hf_dataset["label.rrs.valid"]).reshape(len(raw), -1)
    single = np.flatnonzero(valid.sum(axis=1) == 1)  # frames whose only choice is one slot
    assert single.size > 0
    frame = int(single[0])
    k = int(np.flatnonzero(valid[frame])[0])
    item, sample = raw[frame], ds[frame]
    assert float(sample["completion"]) == 0.0  # a retarget set is never complete at t
    h, a = ds.chunk_size, ds.action_dim
    assert torch.allclose(sample["chunk"], item["label.rrs.action_chunk"].view(-1, h, a)[k])
    assert torch.equal(sample["chunk_pad"], item["label.rrs.action_chunk_pad"].view(-1, h)[k])
    assert int(sample["target_id"]) == int(item["label.rrs.target_id"].reshape(-1)[k])
    assert not torch.allclose(sample["chunk"], item["label.action_chunk"].view(h, a))
    # The mask is the retarget target's region of the stored segmentation.
    seg = read_segmentation(augmented, "agentview", start=frame, stop=frame + 1)[0]
    if (seg == int(sample["target_id"])).any():
        assert sample["masks"][0].sum() > 0


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_rain_tiny_trains_on_the_augmented_demo_and_predicts(augmented: Path,
                                                             tmp_path: Path) -> None:  # fmt: skip
    import rain_model
    from rain_model.request import TrainRequest

    torch.set_num_threads(1)
    req = TrainRequest(dataset=str(augmented), output_dir=str(tmp_path / "run"),
                       preset="rain-tiny", random_encoder=True, stage1_steps=3, stage2_steps=2,
                       groups_per_batch=2, frames_per_group=2, num_workers=0,
                       device="cpu")  # fmt: skip
    result = rain_model.fit(str(augmented), req.to_config(), output_dir=req.output_dir,
                            device="cpu", progress=False)  # fmt: skip
    assert result.finished and result.steps == 5
    policy = rain_model.RainPolicy.from_pretrained(tmp_path / "run")
    item = open_dataset(augmented)[0]
    obs = {"observation.state": item["observation.state"].numpy()}
    for view in ("agentview", "wrist"):
        obs[f"observation.images.{view}"] = item[f"observation.images.{view}"].numpy()
    out = policy.predict(obs, "grasp", seed=0)
    assert out.chunk.shape == (16, 7) and out.plan.shape == (8, 3)
    assert np.all(np.isfinite(out.chunk))
    # the Progress Head has no flow noise (the seed does not move it) but is conditioned on
    # the action type: another type, another completion
    assert policy.predict(obs, "grasp", seed=1).completion == out.completion
    assert policy.predict(obs, "release", seed=0).completion != out.completion
