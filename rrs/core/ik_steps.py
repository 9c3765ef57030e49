"""One IK iteration's joint step, with the joints that rest on a limit frozen.

A joint on a limit whose step points outward is frozen (its Jacobian column zeroed) and
the step recomputed once, so the other joints take over the motion. Two steps:

- :func:`full_step` (6 or more joints): ``J_w^T (J_w J_w^T + lambda^2 I)^-1 e_w`` plus the
  posture pull in the nullspace, ``(I - J_w^+ J_w) k_post (q_post - q)``, with ``J_w`` the
  Jacobian with its rotation rows weighted;
- :func:`reduced_step` (fewer than 6): the task-priority step of :mod:`rrs.core.ik_priority`.

:func:`iterate` is the rest of an iteration of :func:`rrs.core.ik.solve_ik` after its
kinematics (pinocchio's FK, Jacobian and log3): the convergence checks, the step, its cap
and the clamp into the limits. Compiled kernels (:func:`rrs.core._jit.jit`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit
from rrs.core.ik_priority import Vec, dls_step, nullspace_projector, priority_arrays

#: Rotation (rad) a nullspace step must still achieve for the orientation to count as
#: improving (reduced arms).
ROTATION_STALL = 1e-6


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


#: :func:`iterate`'s verdicts.
STEP, CONVERGED, ORIENTATION_LIMITED, OUT_OF_ITERATIONS = 0, 1, 2, 3


@jit
def iterate(jac: NDArray[np.float64], dp: NDArray[np.float64], dr: NDArray[np.float64],
            q: NDArray[np.float64], posture: NDArray[np.float64], lower: NDArray[np.float64],
            upper: NDArray[np.float64], stalled: bool, last: bool,
            params: NDArray[np.float64]) -> tuple[int, Vec, float, float, bool]:  # fmt: skip
    """One iteration of :func:`rrs.core.ik.solve_ik` after its kinematics.

    Args:
        jac: EE Jacobian at q (6, n); dp, dr: position (3,) and rotation (3,) errors there.
        q, posture: Current and posture configurations (n,), rad.
        lower, upper: Joint limits (n,), rad.
        stalled: Whether the last task-priority step could not improve the orientation.
        last: Whether the iteration budget is spent (check only, no step).
        params: damping, rotation weight, posture gain, position tolerance (m), rotation
            tolerance (rad), max step (rad).

    Returns:
        (verdict, next q, position error, rotation error, stalled): the verdict is
        :data:`STEP` (go on from the next q), :data:`CONVERGED`,
        :data:`ORIENTATION_LIMITED` (position met, orientation at the arm's best, for arms
        with fewer than 6 joints) or :data:`OUT_OF_ITERATIONS`.
    """
    damping, weight, gain, pos_tol, rot_tol, max_step = params
    e_p, e_r = np.sqrt(np.dot(dp, dp)), np.sqrt(np.dot(dr, dr))
    if e_p <= pos_tol and e_r <= rot_tol:
        return CONVERGED, q, e_p, e_r, stalled
    if e_p <= pos_tol and stalled:
        return ORIENTATION_LIMITED, q, e_p, e_r, stalled
    if last:
        return OUT_OF_ITERATIONS, q, e_p, e_r, stalled
    if len(q) < 6:
        dq, rot_gain = reduced_step(jac, dp, dr, q, lower, upper, damping, weight)
        stalled = rot_gain < ROTATION_STALL
    else:
        err = np.concatenate((dp, weight * dr))
        dq = full_step(jac, err, q, posture, lower, upper, damping, weight, gain)
    peak = np.max(np.abs(dq))
    if peak > max_step:
        dq = dq * (max_step / peak)
    return STEP, np.minimum(np.maximum(q + dq, lower), upper), e_p, e_r, stalled
