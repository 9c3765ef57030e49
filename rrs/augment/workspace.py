"""The box the synthesised approach of a retarget label set must stay in."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError, DatasetError


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned box the synthesised approach must stay in (m, base frame).

    The default is the box of every EE position the demonstrations visit, grown by a
    margin: the region the data shows to be reachable and free.
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def __post_init__(self) -> None:
        if (
            len(self.lo) != 3
            or len(self.hi) != 3
            or not all(a < b for a, b in zip(self.lo, self.hi, strict=True))
        ):
            raise ConfigError(f"workspace needs lo < hi in x, y, z, got {self.lo}, {self.hi}")

    @classmethod
    def from_positions(cls, positions: NDArray[np.float64], margin: float) -> Workspace:
        """The bounding box of ``positions`` (N, 3) grown by ``margin`` m."""
        p = np.asarray(positions, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3 or len(p) == 0:
            raise DatasetError("workspace needs EE positions (N, 3), got none")
        lo, hi = p.min(axis=0) - margin, p.max(axis=0) + margin
        return cls(tuple(map(float, lo)), tuple(map(float, hi)))  # type: ignore[arg-type]

    @property
    def diagonal(self) -> float:
        """Length of the box's diagonal, m: the farthest apart two points in it can be."""
        return float(np.linalg.norm(np.asarray(self.hi) - np.asarray(self.lo)))

    def outside(self, positions: NDArray[np.float64]) -> float:
        """Largest distance (m) by which ``positions`` (N, 3) leave the box (0: inside)."""
        p = np.asarray(positions, dtype=float)
        lo, hi = np.asarray(self.lo), np.asarray(self.hi)
        return float(np.max(np.maximum(lo - p, 0.0) + np.maximum(p - hi, 0.0), initial=0.0))
