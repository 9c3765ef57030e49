"""The project's one orientation toolkit: scipy ``Rotation`` on (x, y, z, w) quaternions.

Quaternions are (x, y, z, w), as scipy's ``Rotation.as_quat()``; q and -q are the same
orientation, and every interpolation here takes the shorter arc. Everything that
interpolates or compares orientations (the approach of a retarget, EE-delta actions, IK
targets, ROS pose synchronisation, the scripted demonstrations) goes through these functions
rather than quaternion arithmetic of its own.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core._jit import jit
from rrs.core.errors import ConfigError


def slerp(
    quat_start: NDArray[np.float64], quat_end: NDArray[np.float64], fractions: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Spherical linear interpolation at ``fractions`` in [0, 1].

    Closed form on the shorter arc, ``q(f) = (sin((1 - f) W) q0 + sin(f W) q1) / sin W`` with
    ``cos W = |q0 . q1|`` (q1 negated where the dot is negative), which is scipy's
    ``Slerp``, ``q0 exp(f log(q0^-1 q1))``, without building its objects (a test checks the
    two agree to 1e-12); nearly equal ends are interpolated linearly and normalised.

    Args:
        quat_start: Orientation at fraction 0, shape (4,), (x, y, z, w).
        quat_end: Orientation at fraction 1, shape (4,), (x, y, z, w).
        fractions: Interpolation fractions, shape (n,); clipped to [0, 1].

    Returns:
        Unit quaternions, shape (n, 4), (x, y, z, w); the first equals ``quat_start`` and
        the last ``quat_end`` (up to sign) when fractions span [0, 1].
    """
    q0, q1 = np.asarray(quat_start, dtype=float), np.asarray(quat_end, dtype=float)
    if q0.shape != (4,) or q1.shape != (4,):
        raise ConfigError(f"quaternions must have shape (4,), got {q0.shape} and {q1.shape}")
    n0, n1 = math.sqrt(float(q0 @ q0)), math.sqrt(float(q1 @ q1))
    if not (n0 > 0 and n1 > 0 and math.isfinite(n0 + n1)):
        raise ConfigError(f"quaternions must be finite and non-zero, got {q0} and {q1}")
    q0, q1 = q0 / n0, q1 / n1
    dot = float(q0 @ q1)
    if dot < 0.0:  # the shorter arc
        q1, dot = -q1, -dot
    f = np.clip(np.asarray(fractions, dtype=float), 0.0, 1.0)[:, None]
    if dot > 1.0 - 1e-12:  # (nearly) the same orientation
        out = (1.0 - f) * q0 + f * q1
        return np.asarray(out / np.linalg.norm(out, axis=1, keepdims=True))
    angle = math.acos(min(dot, 1.0))
    return np.asarray((np.sin((1.0 - f) * angle) * q0 + np.sin(f * angle) * q1)
                      / math.sin(angle))  # fmt: skip


def slerp_pairs(
    quat_a: NDArray[np.float64], quat_b: NDArray[np.float64], weights: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Row-wise slerp: row i goes ``weights[i]`` of the way from ``quat_a[i]`` to ``quat_b[i]``.

    Args:
        quat_a: Orientations at weight 0, shape (n, 4), (x, y, z, w).
        quat_b: Orientations at weight 1, shape (n, 4).
        weights: Fractions, shape (n,), in [0, 1].

    Returns:
        Unit quaternions (n, 4) with w >= 0.
    """
    ra = Rotation.from_quat(quat_a)
    rel = (ra.inv() * Rotation.from_quat(quat_b)).as_rotvec()
    w = np.asarray(weights, dtype=float).reshape(-1, 1)
    return np.asarray((ra * Rotation.from_rotvec(w * rel)).as_quat(canonical=True))


def relative_rotvec(
    quat_a: NDArray[np.float64], quat_b: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Axis-angle of ``R_b R_a^T``, rad, shape (n, 3) for (n, 4) inputs; angle <= pi.

    In closed form: the quaternion ``q_b conj(q_a)`` of the normalised inputs, taken with
    ``w >= 0``, and ``angle / sin(angle / 2) v`` of its vector part ``v`` (a series below
    1e-3 rad), as scipy's ``as_rotvec`` computes it (a test checks the two agree to 1e-12).
    """
    a = np.ascontiguousarray(quat_a, dtype=float).reshape(-1, 4)
    b = np.ascontiguousarray(quat_b, dtype=float).reshape(-1, 4)
    if a.shape != b.shape:
        raise ConfigError(f"quaternions must have equal shapes, got {a.shape} and {b.shape}")
    out = _relative_rotvec(a, b)
    return out[0] if np.ndim(quat_a) == 1 else out


@jit
def _relative_rotvec(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.empty((len(a), 3))
    for i in range(len(a)):
        na = math.sqrt(a[i, 0] ** 2 + a[i, 1] ** 2 + a[i, 2] ** 2 + a[i, 3] ** 2)
        nb = math.sqrt(b[i, 0] ** 2 + b[i, 1] ** 2 + b[i, 2] ** 2 + b[i, 3] ** 2)
        ax, ay, az, aw = -a[i, 0] / na, -a[i, 1] / na, -a[i, 2] / na, a[i, 3] / na
        bx, by, bz, bw = b[i, 0] / nb, b[i, 1] / nb, b[i, 2] / nb, b[i, 3] / nb
        x = bw * ax + aw * bx + (by * az - bz * ay)
        y = bw * ay + aw * by + (bz * ax - bx * az)
        z = bw * az + aw * bz + (bx * ay - by * ax)
        w = bw * aw - (bx * ax + by * ay + bz * az)
        if w < 0:
            x, y, z, w = -x, -y, -z, -w
        angle = 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), w)
        if angle <= 1e-3:
            scale = 2.0 + angle**2 / 12.0 + 7.0 * angle**4 / 2880.0
        else:
            scale = angle / math.sin(angle / 2.0)
        out[i, 0], out[i, 1], out[i, 2] = scale * x, scale * y, scale * z
    return out


def quat_matrix(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrix (3, 3) of a quaternion (4,) (x, y, z, w), normalised first; (n, 3, 3)
    for (n, 4) quaternions.

    Raises:
        ConfigError: A zero or non-finite quaternion.
    """
    q = np.asarray(quat, dtype=float)
    x, y, z, w = np.moveaxis(q.reshape(-1, 4), 1, 0)
    n2 = x * x + y * y + z * z + w * w
    if not (np.all(n2 > 0.0) and np.all(np.isfinite(n2))):
        raise ConfigError(f"quaternion {quat} has no rotation (zero or non-finite norm)")
    s = 2.0 / n2
    m = np.stack([
        1.0 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w),
        s * (x * y + z * w), 1.0 - s * (x * x + z * z), s * (y * z - x * w),
        s * (x * z - y * w), s * (y * z + x * w), 1.0 - s * (x * x + y * y),
    ], axis=1).reshape(-1, 3, 3)  # fmt: skip
    return m[0] if q.ndim == 1 else m


def angle_between(quat_a: NDArray[np.float64], quat_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation angle between orientations, rad, shape (n,) for (n, 4) inputs (or scalar)."""
    ra, rb = Rotation.from_quat(quat_a), Rotation.from_quat(quat_b)
    return np.asarray((rb * ra.inv()).magnitude())


def continuous_quaternions(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip signs of (T, 4) quaternions so consecutive ones lie in the same hemisphere."""
    out = np.array(quat, dtype=np.float64)
    for t in range(1, len(out)):
        if float(out[t] @ out[t - 1]) < 0.0:
            out[t] = -out[t]
    return out
