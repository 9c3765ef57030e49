"""Stock lerobot training on our datasets: lerobot's own ``train`` entry point, no overrides.

lerobot turns every ``image``/``video`` feature into a camera input and drops batch keys that
do not start with ``observation.`` before the policy sees them, so a label stored as an
image would crash training (and leak ground truth). The policy's input features must be
exactly the dataset's ``observation.*`` features; nothing is downloaded (``HF_HUB_OFFLINE``,
no pretrained backbone).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from dataset_tools.lerobot_info import read_lerobot_info


def _policy(kind: str) -> Any:
    if kind == "act":
        from lerobot.policies.act.configuration_act import ACTConfig

        return ACTConfig(
            pretrained_backbone_weights=None,  # nothing may download
            chunk_size=8,
            n_action_steps=8,
            dim_model=64,
            n_heads=2,
            dim_feedforward=128,
            n_encoder_layers=1,
            n_vae_encoder_layers=1,
            device="cpu",
            push_to_hub=False,
        )
    from lerobot.policies.diffusion.configuration_diffusion import DiffusionConfig

    return DiffusionConfig(
        crop_shape=None,  # 64 px images: the default 84 x 84 crop does not fit
        down_dims=(32, 64),
        diffusion_step_embed_dim=32,
        spatial_softmax_num_keypoints=8,
        num_train_timesteps=10,
        device="cpu",
        push_to_hub=False,
    )


def _train(root: Path, kind: str, out: Path) -> dict[str, Any]:
    """lerobot's ``train`` for 2 steps; returns the saved policy config."""
    from lerobot.configs.default import DatasetConfig
    from lerobot.configs.train import TrainPipelineConfig
    from lerobot.scripts.lerobot_train import train

    cfg = TrainPipelineConfig(
        dataset=DatasetConfig(repo_id=f"local/{root.name}", root=str(root), video_backend="pyav"),
        policy=_policy(kind),
        output_dir=out,
        steps=2,
        batch_size=2,
        num_workers=0,
        log_freq=1,
        save_freq=2,
        eval_freq=0,
        seed=0,
    )
    train(cfg)
    saved = out / "checkpoints" / "last" / "pretrained_model" / "config.json"
    return json.loads(saved.read_text())


@pytest.mark.slow
@pytest.mark.timeout(1800)  # the first case to ask for a dataset fixture builds it (minutes)
# both policies on the plain dataset; ACT on the augmented and the imported ones (the inputs
# lerobot picks depend on the dataset's features, not on the policy)
@pytest.mark.parametrize(("kind", "which"), [("act", "demo_dataset"), ("diffusion", "demo_dataset"),
                                             ("act", "augmented"), ("act", "imported")])
def test_stock_lerobot_train_runs_with_observation_inputs_only(
    kind: str, which: str, request: pytest.FixtureRequest, tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    value = request.getfixturevalue(which)
    root: Path = value[0] if which == "imported" else value  # (root, import summary)
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    saved = _train(root, kind, tmp_path / "run")
    features = read_lerobot_info(root).features
    observed = {k for k in features if k.startswith("observation.")}
    assert set(saved["input_features"]) == observed
    assert "observation.state" in observed and sum(k.startswith("observation.images.")
                                                   for k in observed) == 2  # fmt: skip
    assert set(saved["output_features"]) == {"action"}
    labels = [k for k in features if k.startswith("label.")]
    assert labels and not set(labels) & set(saved["input_features"])  # present, never inputs
