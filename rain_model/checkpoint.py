"""Checkpoints: weights as safetensors, configs as JSON, optimiser state for resuming.

A model directory (``save_pretrained``) holds ``model.safetensors`` (every weight and buffer,
the frozen encoder and the normalisation statistics included, so it is self-contained),
``config.json`` (:class:`RainConfig`) and ``encoder_config.json`` (the DINOv2 architecture).
A training checkpoint ``<output>/checkpoints/step_<N>/`` adds ``training_state.pt``.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_file, save_file

from dataset_tools.output_paths import atomic_output_file, atomic_write_text, replace_dir
from rain_model.configuration_rain import RainConfig
from rain_model.encoders import load_dinov2
from rain_model.modeling_rain import RainModel
from rrs.core.errors import DatasetError

WEIGHTS, CONFIG, ENCODER_CONFIG, STATE = (
    "model.safetensors",
    "config.json",
    "encoder_config.json",
    "training_state.pt",
)


def _write_json(path: Path, data: Any) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def save_pretrained(model: RainModel, config: RainConfig, directory: str | Path) -> Path:
    """Write weights and configs of ``model`` to ``directory`` (created if needed)."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}
    with atomic_output_file(d / WEIGHTS) as tmp:
        save_file(state, str(tmp))
    _write_json(d / CONFIG, config.to_dict())
    _write_json(d / ENCODER_CONFIG, model.encoder.model.config.to_dict())
    return d


def load_pretrained(
    directory: str | Path, *, device: str | torch.device = "cpu"
) -> tuple[RainModel, RainConfig]:
    """Rebuild the model saved by :func:`save_pretrained`; nothing is read from elsewhere."""
    d = Path(directory)
    for name in (WEIGHTS, CONFIG, ENCODER_CONFIG):
        if not (d / name).is_file():
            raise DatasetError(f"{d / name} does not exist: {d} is not a RAIN model directory")
    config = RainConfig.from_dict(json.loads((d / CONFIG).read_text()))
    encoder = load_dinov2(
        config.model.encoder, hf_config=json.loads((d / ENCODER_CONFIG).read_text())
    )
    model = RainModel(config.model, encoder=encoder)
    model.load_state_dict(load_file(str(d / WEIGHTS)), strict=True)
    return model.to(device).eval().requires_grad_(False), config


def checkpoint_dir(output_dir: str | Path, step: int) -> Path:
    """``<output_dir>/checkpoints/step_<step:08d>``."""
    return Path(output_dir) / "checkpoints" / f"step_{step:08d}"


def save_checkpoint(
    model: RainModel,
    config: RainConfig,
    output_dir: str | Path,
    *,
    step: int,
    training_state: dict[str, Any],
    keep_last: int,
) -> Path:
    """Write a resumable checkpoint and delete all but the ``keep_last`` newest ones."""
    final = checkpoint_dir(output_dir, step)
    tmp = final.with_name(final.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    save_pretrained(model, config, tmp)
    torch.save(training_state, tmp / STATE)
    replace_dir(tmp, final)
    for old in list_checkpoints(output_dir)[:-keep_last]:
        shutil.rmtree(old)
    return final


def list_checkpoints(output_dir: str | Path) -> list[Path]:
    """Complete checkpoints of a run, oldest first."""
    root = Path(output_dir) / "checkpoints"
    if not root.is_dir():
        return []
    done = [p for p in root.glob("step_*") if p.suffix != ".tmp" and (p / STATE).is_file()]
    return sorted(done, key=lambda p: int(p.name.split("_")[1]))


def load_training_state(path: str | Path) -> dict[str, Any]:
    """The ``training_state.pt`` of a checkpoint directory."""
    return torch.load(Path(path) / STATE, map_location="cpu", weights_only=True)
