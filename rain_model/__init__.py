"""The bundled RAIN network, trainer (`rain_model.fit`) and policy.

Configurations import without torch::

    from rain_model import get_preset, RainConfig
    cfg = get_preset("rain-tiny")

Torch-backed names load on first use: :func:`fit`, :class:`RainPolicy`, :class:`SubtaskRunner`,
:class:`RainModel`, :class:`RainDataset`, :func:`train` (a :class:`TrainRequest` -> :func:`fit`,
what ``rrs train`` runs).
"""

from __future__ import annotations

import importlib
from typing import Any

from rain_model.configuration_rain import (
    DeployConfig,
    EncoderConfig,
    ModelConfig,
    RainConfig,
    TrainConfig,
)
from rain_model.presets import PRESET_NAMES, get_preset

_LAZY = {
    "fit": "rain_model.trainer",
    "FitResult": "rain_model.trainer",
    "RainPolicy": "rain_model.policy",
    "PolicyOutput": "rain_model.policy",
    "SubtaskRunner": "rain_model.runner",
    "SubtaskSpec": "rain_model.runner",
    "RunResult": "rain_model.runner",
    "RunStatus": "rain_model.runner",
    "RainModel": "rain_model.modeling_rain",
    "RainDataset": "rain_model.data",
    "TrainRequest": "rain_model.request",
    "train": "rain_model.request",
}

__all__ = [
    "PRESET_NAMES",
    "DeployConfig",
    "EncoderConfig",
    "ModelConfig",
    "RainConfig",
    "TrainConfig",
    "get_preset",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # later look-ups skip this hook
        return value
    raise AttributeError(f"module 'rain_model' has no attribute {name!r}")
