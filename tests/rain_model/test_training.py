"""Training with rain_model.fit: overfitting, resuming, checkpoints and the policy round trip."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from rain_model import fit, get_preset
from rain_model.checkpoint import list_checkpoints, load_pretrained
from rain_model.data import RainDataset
from rain_model.loss_log import read_log
from rain_model.policy import RainPolicy
from rain_model.train_stage import lr_factor
from rrs.core.errors import ConfigError


def _cfg(**train):
    base = {"rrs_probability": 0.0, "save_every": 1000, "log_every": 1}
    return get_preset("rain-tiny").replace(train={**base, **train})


def _observation(ds: RainDataset, index: int):
    item = ds.lerobot[index]
    obs = {f"observation.images.{v}": item[f"observation.images.{v}"] for v in ds.views}
    obs["observation.state"] = item["observation.state"].numpy()
    sample = ds[index]
    masks = {v: sample["masks"][i].numpy() for i, v in enumerate(ds.views)}
    return obs, int(sample["action_type"]), masks, sample


def test_lr_schedule_warms_up_then_decays():
    assert lr_factor(0, 10, 110) == pytest.approx(0.1)
    assert lr_factor(9, 10, 110) == pytest.approx(1.0)
    assert lr_factor(60, 10, 110) == pytest.approx(0.5)
    assert lr_factor(110, 10, 110) == pytest.approx(0.0)


@pytest.mark.slow
def test_rain_tiny_overfits_a_handful_of_samples(small_dataset, tmp_path):
    """8 frames: stage-1 and stage-2 losses each fall at least 3x (seen: ~5x and ~11x)."""
    cfg = _cfg(stage1_steps=300, stage2_steps=120, warmup_steps=20)
    result = fit(small_dataset, cfg, output_dir=tmp_path / "run", progress=False)
    rows = read_log(tmp_path / "run")
    s1 = [r["loss"] for r in rows if r["stage"] == "plandit"]
    s2 = [r["loss"] for r in rows if r["stage"] == "progress"]
    assert len(s1) == 300 and len(s2) == 120
    assert np.mean(s1[-30:]) < np.mean(s1[:10]) / 3
    assert np.mean(s2[-10:]) < np.mean(s2[:5]) / 3
    ds = RainDataset(small_dataset, image_size=32)
    policy = RainPolicy(result.model, result.config, seed=0)
    errors, spread, switch_ok = [], [], []
    plan_mean = result.model.normalizer.plan_mean.numpy()
    for i in range(len(ds)):
        obs, at, masks, sample = _observation(ds, i)
        out = policy.predict(obs, at, masks)
        errors.append(np.abs(out.plan - sample["plan"].numpy()).mean())
        spread.append(np.abs(sample["plan"].numpy() - plan_mean).mean())
        switch_ok.append((out.completion >= 0.7) == (sample["completion"].item() == 1.0))
    # 4-step flow samples land within half the labels' spread; completion is told apart at 0.7
    assert np.mean(errors) < 0.5 * np.mean(spread)
    assert all(switch_ok)


@pytest.mark.slow
def test_two_step_train_resume_and_predict_round_trip(small_dataset, tmp_path):
    cfg = _cfg(stage1_steps=3, stage2_steps=2, warmup_steps=2)
    whole = fit(small_dataset, cfg, output_dir=tmp_path / "whole", progress=False)
    part = fit(small_dataset, cfg, output_dir=tmp_path / "split", max_steps=2, progress=False)
    assert (part.steps, part.finished) == (2, False)
    with pytest.raises(ConfigError, match="resume=True"):
        fit(small_dataset, cfg, output_dir=tmp_path / "split", progress=False)
    mid = fit(
        small_dataset, cfg, output_dir=tmp_path / "split", resume=True, max_steps=4, progress=False
    )  # into stage 2: restores stage 1's end, starts stage 2's optimiser
    assert (mid.resumed_from, mid.steps) == (2, 4)
    rest = fit(small_dataset, cfg, output_dir=tmp_path / "split", resume=True, progress=False)
    assert (rest.resumed_from, rest.steps, rest.finished) == (4, 5, True)
    a, b = whole.model.state_dict(), rest.model.state_dict()
    assert a.keys() == b.keys()
    for k in a:
        torch.testing.assert_close(a[k], b[k], rtol=0, atol=0, msg=k)
    assert [r["loss"] for r in read_log(tmp_path / "whole")] == [
        r["loss"] for r in read_log(tmp_path / "split")
    ]
    assert len(list_checkpoints(tmp_path / "split")) == cfg.train.keep_last
    png = (tmp_path / "split" / "loss_curves.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"

    ds = RainDataset(small_dataset, image_size=32)
    obs, at, masks, _ = _observation(ds, 3)
    loaded = RainPolicy.from_pretrained(tmp_path / "split")
    out = loaded.predict(obs, at, masks, seed=11)
    ref = RainPolicy(whole.model, whole.config).predict(obs, at, masks, seed=11)
    np.testing.assert_array_equal(out.chunk, ref.chunk)
    np.testing.assert_array_equal(out.plan, ref.plan)
    assert out.completion == ref.completion
    assert out.chunk.shape == (16, 7) and out.plan.shape == (8, 3)
    # another seed draws other noise: the flow sampler really starts from it
    assert not np.array_equal(loaded.predict(obs, at, masks, seed=12).chunk, out.chunk)


@pytest.mark.slow
def test_checkpoint_reloads_to_identical_outputs(small_dataset, tmp_path):
    result = fit(
        small_dataset,
        _cfg(stage1_steps=2, stage2_steps=1, warmup_steps=1),
        output_dir=tmp_path / "run",
        progress=False,
    )
    model, config = load_pretrained(list_checkpoints(tmp_path / "run")[-1])
    assert config == result.config
    images, masks = torch.rand(2, 2, 3, 32, 32), (torch.rand(2, 2, 32, 32) > 0.7).float()
    state, types = torch.randn(2, 8), torch.tensor([0, 1])
    outs = [
        m.predict(images, masks, state, types, generator=torch.Generator().manual_seed(3))
        for m in (result.model, model)
    ]
    torch.testing.assert_close(outs[0].chunk, outs[1].chunk, rtol=0, atol=0)
    torch.testing.assert_close(outs[0].plan, outs[1].plan, rtol=0, atol=0)
    torch.testing.assert_close(
        outs[0].progress.completion_logit, outs[1].progress.completion_logit, rtol=0, atol=0
    )


@pytest.mark.slow
def test_retarget_training_and_policy_input_errors(rain_dataset, tmp_path):
    result = fit(
        rain_dataset,
        _cfg(stage1_steps=2, stage2_steps=1, rrs_probability=0.5),
        output_dir=tmp_path / "run",
        progress=False,
    )
    assert result.config.model.views == ("agentview", "wrist")
    assert result.config.model.action_types == ("grasp", "release", "open", "close")
    policy = RainPolicy(result.model, result.config)
    obs = {
        "agentview": np.zeros((32, 32, 3), np.uint8),
        "wrist": np.zeros((32, 32, 3), np.uint8),
        "observation.state": np.zeros(8, np.float32),
    }
    assert policy.predict(obs, "release").chunk.shape == (16, 7)
    with pytest.raises(ConfigError, match="grasp"):
        policy.predict(obs, "push")
    with pytest.raises(ConfigError, match="top"):
        policy.predict(obs, "grasp", {"top": np.zeros((32, 32))})
    with pytest.raises(ConfigError, match="observation.state"):
        policy.predict({**obs, "observation.state": np.zeros(3)}, "grasp")
