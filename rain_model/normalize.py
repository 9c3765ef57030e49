"""Normalisation of state, actions and plan waypoints with dataset statistics.

Each quantity is mapped to ``(x - mean) / std`` per dimension; the statistics live in the
model as buffers so a checkpoint un-normalises its own predictions. Plan waypoints share one
per-axis (x, y, z) statistic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor, nn

STD_FLOOR = 1e-3  # dimensions that barely vary are not blown up


@dataclass(frozen=True)
class NormStats:
    """Means and standard deviations (float arrays) of state (S,), action (A,), plan (3,)."""

    state_mean: np.ndarray
    state_std: np.ndarray
    action_mean: np.ndarray
    action_std: np.ndarray
    plan_mean: np.ndarray
    plan_std: np.ndarray

    @staticmethod
    def identity(state_dim: int, action_dim: int) -> NormStats:
        """Zero means and unit deviations."""
        z, o = np.zeros, np.ones
        return NormStats(z(state_dim), o(state_dim), z(action_dim), o(action_dim), z(3), o(3))


class Normalizer(nn.Module):
    """Buffers ``<name>_mean`` / ``<name>_std`` for state, action and plan."""

    NAMES = ("state", "action", "plan")

    def __init__(self, stats: NormStats):
        super().__init__()
        for name in self.NAMES:
            mean = torch.as_tensor(np.asarray(getattr(stats, f"{name}_mean")), dtype=torch.float32)
            std = torch.as_tensor(np.asarray(getattr(stats, f"{name}_std")), dtype=torch.float32)
            self.register_buffer(f"{name}_mean", mean.clone())
            self.register_buffer(f"{name}_std", std.clamp_min(STD_FLOOR).clone())

    def normalize(self, name: str, x: Tensor) -> Tensor:
        """(x - mean) / std over the last dimension."""
        return (x - getattr(self, f"{name}_mean")) / getattr(self, f"{name}_std")

    def unnormalize(self, name: str, x: Tensor) -> Tensor:
        """Inverse of :meth:`normalize`."""
        return x * getattr(self, f"{name}_std") + getattr(self, f"{name}_mean")
