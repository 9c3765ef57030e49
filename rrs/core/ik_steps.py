"""One IK iteration's joint step, with the joints that rest on a limit frozen.

A joint on a limit whose step points outward is frozen (its Jacobian column zeroed) and
the step recomputed once, so the other joints take over the motion. Two steps:

- :func:`full_step` (6 or more joints): ``J_w^T (J_w J_w^T + lambda^2 I)^-1 e_w`` plus the
  posture pull in the nullspace, ``(I - J_w^+ J_w) k_post (q_post - q)``, with ``J_w`` the
  Jacobian with its rotation rows weighted;
- :func:`reduced_step` (fewer than 6): the task-priority step of :mod:`rrs.core.ik_priority`.

Compiled kernels (:func:`rrs.core._jit.jit`); :func:`rrs.core.ik.solve_ik` calls them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit
from rrs.core.ik_priority import Vec, dls_step, nullspace_projector, priority_arrays


@jit
def _blocked(q: NDArray[np.float64], dq: NDArray[np.float64], lower: NDArray[np.float64],
             upper: NDArray[np.float64]) -> NDArray[np.bool_]:  # fmt: skip
    """Joints on a limit whose step points outward, shape (n,)."""
    return ((q <= lower) & (dq < 0)) | ((q >= upper) & (dq > 0))


@jit
def full_step(jac: NDArray[np.float64], err: NDArray[np.float64], q: NDArray[np.float64],
              posture: NDArray[np.float64], lower: NDArray[np.float64],
              upper: NDArray[np.float64], damping: float, rotation_weight: float,
              posture_gain: float) -> NDArray[np.float64]:  # fmt: skip
    """Weighted DLS step plus the nullspace posture pull, shape (n,).

    Args:
        jac: EE Jacobian (6, n), rows (v, omega) in base-frame axes.
        err: Weighted pose error (6,): position (m), then rotation times the weight.
        q, posture: Current and posture configurations (n,), rad.
        lower, upper: Joint limits (n,), rad.
        damping, rotation_weight, posture_gain: :class:`rrs.core.ik.IKConfig`'s.
    """
    jw = jac.copy()
    jw[3:] *= rotation_weight
    pull = posture_gain * (posture - q)
    dq = dls_step(jw, err, damping) + np.dot(nullspace_projector(jw), pull)
    blocked = _blocked(q, dq, lower, upper)
    if blocked.any():
        for j in np.flatnonzero(blocked):
            jw[:, j] = 0.0
        dq = dls_step(jw, err, damping) + np.dot(nullspace_projector(jw), pull)
    return dq


@jit
def reduced_step(jac: NDArray[np.float64], dp: NDArray[np.float64], dr: NDArray[np.float64],
                 q: NDArray[np.float64], lower: NDArray[np.float64], upper: NDArray[np.float64],
                 damping: float, rotation_weight: float) -> tuple[Vec, float]:  # fmt: skip
    """Task-priority step (dq (n,), rad) and the rotation its nullspace part achieves, rad.

    Args:
        jac: EE Jacobian (6, n), rows (v, omega) in base-frame axes.
        dp, dr: Position error (3,), m, and rotation error (3,), rad.
        q: Current configuration (n,), rad.
        lower, upper: Joint limits (n,), rad.
        damping, rotation_weight: :class:`rrs.core.ik.IKConfig`'s.
    """
    jac = jac.copy()
    dq, gain = priority_arrays(jac, dp, dr, damping, rotation_weight)
    blocked = _blocked(q, dq, lower, upper)
    if blocked.any():
        for j in np.flatnonzero(blocked):
            jac[:, j] = 0.0
        dq, gain = priority_arrays(jac, dp, dr, damping, rotation_weight)
    return dq, gain
