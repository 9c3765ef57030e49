"""Frozen pretrained encoders: DINOv2 for images, CLIP text for action-type words.

Both load from local directories only (``save_pretrained`` layout); nothing downloads. With no
path, the DINOv2 architecture of :class:`EncoderConfig` is built with random weights, which is
what tests, benchmarks and :meth:`RainPolicy.from_pretrained` (which then loads the saved
weights) use.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from rain_model.configuration_rain import EncoderConfig
from rrs.core._optional import require
from rrs.core.errors import ConfigError

_IMAGENET_MEAN = (0.485, 0.456, 0.406)
_IMAGENET_STD = (0.229, 0.224, 0.225)


def _check_local_dir(field: str, path: str | None, what: str) -> Path:
    if not path:
        raise ConfigError(f"{field} is not set: pass a local directory holding {what}")
    p = Path(path).expanduser()
    if not (p / "config.json").is_file():
        raise ConfigError(
            f"{field}={path!r} is not a local model directory (no config.json): pass a directory "
            f"holding {what}; nothing is downloaded at run time"
        )
    return p


def dinov2_config(cfg: EncoderConfig) -> Any:
    """The ``transformers.Dinov2Config`` of the architecture ``cfg`` describes."""
    transformers = require("transformers")
    return transformers.Dinov2Config(
        hidden_size=cfg.hidden_size,
        num_hidden_layers=cfg.num_layers,
        num_attention_heads=cfg.num_heads,
        patch_size=cfg.patch_size,
        image_size=cfg.image_size,
    )


def load_dinov2(cfg: EncoderConfig, *, hf_config: dict[str, Any] | None = None) -> nn.Module:
    """A ``Dinov2Model``: from a saved ``hf_config`` dict (random weights, to be overwritten by
    a checkpoint), from ``cfg.path``, or with random weights when ``cfg.pretrained`` is False.

    Raises:
        ConfigError: ``cfg.path`` is not a local model directory, or the loaded model's width
            differs from ``encoder.hidden_size``.
    """
    transformers = require("transformers")
    if hf_config is not None:
        return transformers.Dinov2Model(transformers.Dinov2Config.from_dict(hf_config))
    if cfg.path is None and not cfg.pretrained:
        return transformers.Dinov2Model(dinov2_config(cfg))
    what = (
        f"DINOv2 weights ({cfg.hidden_size}-wide, Dinov2Model.save_pretrained layout, e.g. a "
        "snapshot of facebook/dinov2-small or -large), or set encoder.pretrained=False to use "
        "a random-initialised encoder"
    )
    path = _check_local_dir("encoder.path", cfg.path, what)
    model = transformers.Dinov2Model.from_pretrained(str(path), local_files_only=True)
    if model.config.hidden_size != cfg.hidden_size:
        raise ConfigError(
            f"encoder.hidden_size={cfg.hidden_size} but the DINOv2 at {path} is "
            f"{model.config.hidden_size} wide; choose the matching preset or set the field"
        )
    if model.config.patch_size != cfg.patch_size:
        raise ConfigError(
            f"encoder.patch_size={cfg.patch_size} but the DINOv2 at {path} uses "
            f"{model.config.patch_size}-pixel patches"
        )
    return model


class VisionEncoder(nn.Module):
    """Frozen DINOv2: images (B, 3, H, W) in [0, 1] -> patch tokens (B, h*w, d).

    Images are resized to ``image_size`` and ImageNet-normalised; the CLS token is dropped.
    The encoder stays in eval mode and out of autograd whatever the parent module does.
    """

    mean: Tensor
    std: Tensor

    def __init__(self, cfg: EncoderConfig, model: nn.Module):
        super().__init__()
        self.cfg = cfg
        self.model: Any = model.eval().requires_grad_(False)
        self.register_buffer("mean", torch.tensor(_IMAGENET_MEAN).view(1, 3, 1, 1), False)
        self.register_buffer("std", torch.tensor(_IMAGENET_STD).view(1, 3, 1, 1), False)

    def train(self, mode: bool = True) -> VisionEncoder:
        """Keep the frozen encoder in eval mode."""
        super().train(False)
        return self

    @torch.no_grad()
    def forward(self, images: Tensor) -> Tensor:
        """Patch tokens (B, h*w, d) of ``images`` (B, 3, H, W), values in [0, 1]."""
        size = self.cfg.image_size
        if images.shape[-2:] != (size, size):
            images = F.interpolate(images, size=(size, size), mode="bilinear", antialias=True)
        out = self.model(pixel_values=(images - self.mean) / self.std)
        return out.last_hidden_state[:, 1:]


@torch.no_grad()
def clip_word_features(words: Sequence[str], path: str | None, *, expected_dim: int) -> Tensor:
    """Frozen CLIP text embeddings (pooled output) of ``words`` -> (len(words), clip_dim).

    Args:
        words: The action-type vocabulary, e.g. ``("grasp", "release", "open", "close")``.
        path: Local directory with a ``CLIPTextModel`` and its ``CLIPTokenizer`` files.
        expected_dim: ``model.clip_dim``; the model's width must match it.

    Raises:
        ConfigError: no usable path, or a width mismatch.
    """
    transformers = require("transformers")
    what = "a CLIP text model and tokenizer (CLIPTextModel + CLIPTokenizer save_pretrained)"
    p = _check_local_dir("model.clip_path", path, what)
    tokenizer = transformers.CLIPTokenizer.from_pretrained(str(p), local_files_only=True)
    model = transformers.CLIPTextModel.from_pretrained(str(p), local_files_only=True).eval()
    if model.config.hidden_size != expected_dim:
        raise ConfigError(
            f"model.clip_dim={expected_dim} but the CLIP text model at {p} is "
            f"{model.config.hidden_size} wide"
        )
    tokens = tokenizer(list(words), padding=True, return_tensors="pt")
    return model(**tokens).pooler_output.float()
