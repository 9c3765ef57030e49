"""Named presets: ``rain-s`` and ``rain-l`` as the paper's Tab. 3 gives them, ``rain-tiny``.

``rain-s``: DINOv2 ViT-S/14 (384) + CLIP ViT-B/32 text (512), hidden 768, 12 blocks / 12 heads.
``rain-l``: DINOv2 ViT-L/14 (1024) + CLIP ViT-L/14 text (768), hidden 1024, 12 blocks / 12 heads.
``rain-tiny``: a tiny random DINOv2 (32-wide, 2 layers, 8-px patches on 32-px images), hidden
64, 2 blocks / 4 heads, for CPU tests and the demo; its schedule is short. It adds the target
geometry tokens beside TCE (``model.target_geometry``, what lifted it in the diagnostic
ladder); ``rrs train --no-target-geometry`` trains the paper's TCE alone.
"""

from __future__ import annotations

from rain_model.configuration_rain import (
    DeployConfig,
    EncoderConfig,
    ModelConfig,
    RainConfig,
    TrainConfig,
)
from rrs.core.errors import choice_error

_PRESETS: dict[str, RainConfig] = {
    "rain-s": RainConfig(
        name="rain-s",
        model=ModelConfig(
            encoder=EncoderConfig(hidden_size=384, num_layers=12, num_heads=6),
            clip_dim=512,
            hidden_size=768,
            num_blocks=12,
            num_heads=12,
            head_dim=64,
        ),
    ),
    "rain-l": RainConfig(
        name="rain-l",
        model=ModelConfig(
            encoder=EncoderConfig(hidden_size=1024, num_layers=24, num_heads=16),
            clip_dim=768,
            hidden_size=1024,
            num_blocks=12,
            num_heads=12,
            head_dim=64,
            time_conditioning="adaln_single",
        ),
    ),
    "rain-tiny": RainConfig(
        name="rain-tiny",
        model=ModelConfig(
            encoder=EncoderConfig(
                pretrained=False,
                hidden_size=32,
                num_layers=2,
                num_heads=2,
                patch_size=8,
                image_size=32,
            ),
            clip_dim=32,
            hidden_size=64,
            num_blocks=2,
            num_heads=4,
            head_dim=16,
            tarln_hidden=16,
            # the mask's position at the input resolution (docs/results/ladder.md: 2/20 ->
            # 13/20 in-distribution); --no-target-geometry is the paper's TCE alone
            target_geometry=True,
        ),
        train=TrainConfig(
            lr=1e-3,
            warmup_steps=10,
            stage1_steps=200,
            stage2_steps=50,
            mixed_precision=False,
            groups_per_batch=2,
            frames_per_group=4,
            num_workers=0,
            save_every=100,
            log_every=1,
            cache_frames=16384,
        ),
        deploy=DeployConfig(),
    ),
}

PRESET_NAMES: tuple[str, ...] = tuple(_PRESETS)


def get_preset(name: str) -> RainConfig:
    """The preset called ``name``; raises :class:`ConfigError` listing the valid names."""
    if name not in _PRESETS:
        raise choice_error("preset", name, PRESET_NAMES)
    return _PRESETS[name]
