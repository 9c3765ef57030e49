"""Orientation along the approach: slerp from the current to the junction orientation.

Quaternions are (x, y, z, w), as scipy's ``Rotation.as_quat()``. The slerp takes the
shorter arc (scipy composes rotations, so q and -q are the same orientation).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.errors import ConfigError


def slerp(
    quat_start: NDArray[np.float64], quat_end: NDArray[np.float64], fractions: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Spherical linear interpolation at ``fractions`` in [0, 1].

    Args:
        quat_start: Orientation at fraction 0, shape (4,), (x, y, z, w).
        quat_end: Orientation at fraction 1, shape (4,), (x, y, z, w).
        fractions: Interpolation fractions, shape (n,); clipped to [0, 1].

    Returns:
        Unit quaternions, shape (n, 4), (x, y, z, w); the first equals ``quat_start`` and
        the last ``quat_end`` (up to sign normalisation) when fractions span [0, 1].
    """
    q0, q1 = np.asarray(quat_start, dtype=float), np.asarray(quat_end, dtype=float)
    if q0.shape != (4,) or q1.shape != (4,):
        raise ConfigError(f"quaternions must have shape (4,), got {q0.shape} and {q1.shape}")
    f = np.clip(np.asarray(fractions, dtype=float), 0.0, 1.0)
    r0 = Rotation.from_quat(q0)
    delta = (Rotation.from_quat(q1) * r0.inv()).as_rotvec()
    return np.asarray((Rotation.from_rotvec(f[:, None] * delta) * r0).as_quat())


def angle_between(quat_a: NDArray[np.float64], quat_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation angle between orientations, rad, shape (n,) for (n, 4) inputs (or scalar)."""
    ra, rb = Rotation.from_quat(quat_a), Rotation.from_quat(quat_b)
    return np.asarray((rb * ra.inv()).magnitude())
