"""The IK step of arms with fewer than 6 joints: position first, orientation as far as it goes.

An arm with n < 6 joints cannot follow an arbitrary EE pose. The step is task-priority
least squares: the position task is solved first, the rotation task only inside its
nullspace, so position is held exactly wherever the arm reaches and orientation follows
as closely as the remaining freedom allows::

    dq_p = J_p^T (J_p J_p^T + lambda^2 I)^-1 e_p
    N    = I - J_p^+ J_p
    dq   = dq_p + N (J_r N)^T (J_r N (J_r N)^T + lambda^2 I)^-1 (w e_r - w J_r dq_p)

with ``J_p``/``J_r`` the position/rotation rows of the base-frame Jacobian and ``w`` the
rotation weight. The orientation is at the arm's best when the rotation the nullspace
step would still achieve, ``|J_r N z|``, vanishes; the remaining rotation error is the
residual the solver reports.

The functions are compiled kernels (:func:`rrs.core._jit.jit`): arrays in, arrays out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class PriorityStep:
    """One task-priority step.

    Attributes:
        dq: Joint step, shape (n,), rad.
        rotation_gain: Rotation (rad) the nullspace part of the step achieves,
            ``|J_r N z|``; ~0 when the orientation cannot improve without moving the EE.
    """

    dq: NDArray[np.float64]
    rotation_gain: float


@jit
def _gram_inverse(jac: NDArray[np.float64], damping: float) -> tuple[NDArray[np.float64], bool]:
    """``(J J^T + lambda^2 I)^-1`` (m, m) by Cholesky in loops (the matrices are at most
    6 x 6, too small for LAPACK's call overhead), and whether the matrix was positive
    definite (False: the inverse is not computed)."""
    m, n = jac.shape
    low = np.zeros((m, m))
    for i in range(m):
        for j in range(i + 1):
            s = damping**2 if i == j else 0.0
            for k in range(n):
                s += jac[i, k] * jac[j, k]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            if i == j:
                if not s > 0.0:
                    return low, False
                low[i, i] = math.sqrt(s)
            else:
                low[i, j] = s / low[j, j]
    inv_low = np.zeros((m, m))  # L^-1, then (L L^T)^-1 = L^-T L^-1
    for i in range(m):
        inv_low[i, i] = 1.0 / low[i, i]
        for j in range(i):
            s = 0.0
            for k in range(j, i):
                s -= low[i, k] * inv_low[k, j]
            inv_low[i, j] = s / low[i, i]
    return np.dot(inv_low.T.copy(), inv_low), True


@jit
def dls_step(jac: NDArray[np.float64], err: NDArray[np.float64],
             damping: float) -> NDArray[np.float64]:  # fmt: skip
    """Damped least-squares step ``J^T (J J^T + lambda^2 I)^-1 e``, shape (n,)."""
    inv, ok = _gram_inverse(jac, damping)
    if not ok:  # lambda = 0 and J rank deficient: the least-norm step
        return np.dot(np.linalg.pinv(jac, 1e-6), err)
    return np.dot(jac.T, np.dot(inv, err))


@jit
def nullspace_projector(jac: NDArray[np.float64]) -> NDArray[np.float64]:
    """``I - J^+ J`` (n, n) with ``J^+ = J^T (J J^T)^-1``; SVD when J J^T is near-singular."""
    inv, ok = _gram_inverse(jac, 0.0)
    pinv = np.dot(jac.T, inv) if ok else np.linalg.pinv(jac, 1e-6)
    if not np.all(np.abs(pinv) < 1e4):
        pinv = np.linalg.pinv(jac, 1e-6)
    null = -np.dot(np.ascontiguousarray(pinv), jac)  # the branches differ in layout
    for k in range(len(null)):
        null[k, k] += 1.0
    return null


@jit
def priority_arrays(jac: NDArray[np.float64], dp: NDArray[np.float64], dr: NDArray[np.float64],
                    damping: float, rotation_weight: float) -> tuple[Vec, float]:  # fmt: skip
    """:func:`priority_step` as arrays: (dq (n,), rotation gain)."""
    jp = jac[:3].copy()
    jr = jac[3:] * rotation_weight
    dq_p = dls_step(jp, dp, damping)
    null = nullspace_projector(jp)
    jrn = np.dot(jr, null)
    z = dls_step(jrn, rotation_weight * dr - np.dot(jr, dq_p), damping)
    dq_r = np.dot(null, z)
    rot = np.dot(jac[3:].copy(), dq_r)
    return dq_p + dq_r, math.sqrt(np.dot(rot, rot))


def priority_step(
    jac: NDArray[np.float64],
    dp: NDArray[np.float64],
    dr: NDArray[np.float64],
    *,
    damping: float,
    rotation_weight: float,
) -> PriorityStep:
    """Position-first, rotation-second least-squares step.

    Args:
        jac: EE Jacobian (6, n), rows (v, omega) in base-frame axes.
        dp: Position error (3,), m.
        dr: Rotation error (3,) as a rotation vector in base-frame axes, rad.
        damping: lambda of both damped solves.
        rotation_weight: w, metres per radian of the rotation task (scales its damping
            relative to the position task).
    """
    jac = np.ascontiguousarray(jac, dtype=float)
    dp, dr = np.asarray(dp, dtype=float), np.asarray(dr, dtype=float)
    dq, gain = priority_arrays(jac, dp, dr, float(damping), float(rotation_weight))
    return PriorityStep(dq=dq, rotation_gain=float(gain))
