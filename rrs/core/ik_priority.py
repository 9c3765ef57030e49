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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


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


def dls_step(jac: NDArray[np.float64], err: NDArray[np.float64],
             damping: float) -> NDArray[np.float64]:  # fmt: skip
    """Damped least-squares step ``J^T (J J^T + lambda^2 I)^-1 e``, shape (n,)."""
    jjt = jac @ jac.T
    jjt.flat[:: len(jjt) + 1] += damping**2  # + lambda^2 I
    return np.asarray(jac.T @ np.linalg.solve(jjt, err))


def nullspace_projector(jac: NDArray[np.float64]) -> NDArray[np.float64]:
    """``I - J^+ J`` (n, n) with ``J^+ = J^T (J J^T)^-1``; SVD when J J^T is near-singular."""
    try:
        pinv = jac.T @ np.linalg.inv(jac @ jac.T)
    except np.linalg.LinAlgError:
        pinv = None
    if pinv is None or not np.all(np.abs(pinv) < 1e4):
        pinv = np.linalg.pinv(jac, rcond=1e-6)
    null = -(pinv @ jac)
    null.flat[:: len(null) + 1] += 1.0
    return np.asarray(null)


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
    jp, jr = jac[:3], jac[3:] * rotation_weight
    dq_p = dls_step(jp, dp, damping)
    null = nullspace_projector(jp)
    jrn = jr @ null
    z = dls_step(jrn, rotation_weight * dr - jr @ dq_p, damping)
    dq_r = null @ z
    rot = jac[3:] @ dq_r
    return PriorityStep(dq=dq_p + dq_r, rotation_gain=float(np.sqrt(rot @ rot)))
