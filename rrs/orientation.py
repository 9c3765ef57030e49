"""Orientation along the approach: slerp from the current to the junction orientation.

Quaternions are (x, y, z, w), as scipy's ``Rotation.as_quat()``. The slerp takes the
shorter arc (q and -q are the same orientation).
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
    q0, q1 = q0 / np.linalg.norm(q0), q1 / np.linalg.norm(q1)
    f = np.clip(np.asarray(fractions, dtype=float), 0.0, 1.0)[:, None]
    dot = float(q0 @ q1)
    if dot < 0.0:  # q and -q are one orientation: take the shorter arc
        q1, dot = -q1, -dot
    theta = float(np.arccos(min(dot, 1.0)))
    if theta < 1e-8:
        out = (1.0 - f) * q0 + f * q1
    else:
        out = (np.sin((1.0 - f) * theta) * q0 + np.sin(f * theta) * q1) / np.sin(theta)
    return np.asarray(out / np.linalg.norm(out, axis=1, keepdims=True))


def angle_between(quat_a: NDArray[np.float64], quat_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation angle between orientations, rad, shape (n,) for (n, 4) inputs (or scalar)."""
    ra, rb = Rotation.from_quat(quat_a), Rotation.from_quat(quat_b)
    return np.asarray((rb * ra.inv()).magnitude())
