"""Noise injected into a demonstrator's executed joint targets (DART, Laskey et al. 2017).

A behaviour-cloned policy drifts off its demonstrations and meets states no demonstration
visited; with no example of a recovery it drifts further. DART's remedy is to perturb the
*executed* commands of the demonstrator while recording the expert's *intended* ones as the
labels. Joint-absolute labels are the clean plan, so every perturbed frame is labelled with
the way back to it.

The perturbation is an Ornstein-Uhlenbeck process per arm joint, advanced once per physics
step of ``dt`` seconds:

    n_{k+1} = a n_k + d_k sigma sqrt(1 - a^2) xi_k,   a = exp(-dt / tau),   xi_k ~ N(0, I)

With the drive ``d_k = 1`` its stationary standard deviation is ``sigma`` and its
autocorrelation at lag ``t`` is ``exp(-t / tau)``. With ``d_k = 0`` it decays as
``exp(-t / tau)``: the demonstrator drives it during full-speed transfers and lets it decay
during slow approaches and dwells, so every interaction starts from the recovered path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError


@dataclass(frozen=True)
class JointNoise:
    """Options of the injected perturbation.

    Attributes:
        sigma: Stationary standard deviation per arm joint (rad); 0 disables it.
        tau: Correlation (and decay) time (s).
    """

    sigma: float = 0.0
    tau: float = 0.3

    def __post_init__(self) -> None:
        if not (math.isfinite(self.sigma) and 0.0 <= self.sigma <= 0.2):
            raise ConfigError(f"joint noise sigma={self.sigma}: must be in 0..0.2 rad")
        if not (math.isfinite(self.tau) and self.tau > 0.0):
            raise ConfigError(f"joint noise tau={self.tau}: must be a positive number of seconds")

    @property
    def enabled(self) -> bool:
        """Whether any noise is injected."""
        return self.sigma > 0.0


class OrnsteinUhlenbeck:
    """The perturbation process of :class:`JointNoise` for ``dim`` joints.

    Args:
        noise: sigma (rad) and tau (s).
        dim: Number of joints.
        dt: Step (s), the simulator's physics timestep.
        rng: Source of the innovations ``xi``.
    """

    def __init__(self, noise: JointNoise, *, dim: int, dt: float,
                 rng: np.random.Generator) -> None:  # fmt: skip
        if dim < 1 or not dt > 0.0:
            raise ConfigError(f"OrnsteinUhlenbeck needs dim >= 1 and dt > 0 (got {dim}, {dt})")
        self.noise, self.rng = noise, rng
        self.a = math.exp(-dt / noise.tau)
        self._gain = noise.sigma * math.sqrt(1.0 - self.a**2)
        self.value: NDArray[np.float64] = np.zeros(dim)

    def step(self, drive: float) -> NDArray[np.float64]:
        """Advance one step with drive ``d`` (0..1); returns the offset (dim,) in rad."""
        xi = self.rng.standard_normal(self.value.shape)
        self.value = self.a * self.value + drive * self._gain * xi
        return self.value
