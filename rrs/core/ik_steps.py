"""One IK iteration's joint step, with the joints that rest on a limit frozen.

A joint on a limit whose step points outward is frozen (its Jacobian column zeroed) and
the step recomputed once, so the other joints take over the motion. Two steps:

- :func:`full_step` (6 or more joints): ``J_w^T (J_w J_w^T + lambda^2 I)^-1 e_w`` plus the
  posture pull in the nullspace, ``(I - J_w^+ J_w) k_post (q_post - q)``, with ``J_w`` the
  Jacobian with its rotation rows weighted;
- :func:`reduced_step` (fewer than 6): the task-priority step of :mod:`rrs.core.ik_priority`.

:func:`iterate` is the rest of an iteration of :func:`rrs.core.ik.solve_ik` after its
kinematics: the convergence checks, the step, its cap and the clamp into the limits.
:func:`solve` is the whole solve on a :class:`rrs.core.chain.Chain`, kinematics included;
arms without one take pinocchio's FK, Jacobian and log3 in Python around :func:`iterate`.
Compiled kernels (:func:`rrs.core._jit.jit`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit
from rrs.core.chain import fk_jacobian, log3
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


@jit
def solve(kinds: Any, placements: Any, axes: Any, ee: Any, p_target: Vec, r_target: Any,
          q: Vec, posture: Vec, lower: Vec, upper: Vec, params: Vec,
          max_iterations: int) -> tuple[int, Vec, float, float, int]:  # fmt: skip
    """:func:`rrs.core.ik.solve_ik` on a :class:`rrs.core.chain.Chain` (its arrays first):
    (verdict, q, position error, rotation error, iterations), as :func:`iterate` says."""
    stalled, e_p, e_r = False, 0.0, 0.0
    for it in range(max_iterations + 1):
        p, r, jac = fk_jacobian(kinds, placements, axes, ee, q)
        dr = log3(np.dot(r_target, r.T))
        verdict, q_next, e_p, e_r, stalled = iterate(jac, p_target - p, dr, q, posture, lower,
                                                     upper, stalled, it == max_iterations,
                                                     params)  # fmt: skip
        if verdict != STEP:
            return verdict, q, e_p, e_r, it
        q = q_next
    return OUT_OF_ITERATIONS, q, e_p, e_r, max_iterations


@jit
def solve_path(kinds: Any, placements: Any, axes: Any, ee: Any, positions: Any,
               rotations: Any, q_init: Vec, postures: Any, lower: Vec, upper: Vec,
               params: Vec, max_iterations: int) -> tuple[Any, Any, Any, Any, int]:  # fmt: skip
    """:func:`rrs.core.ik.solve_ik_path` on a chain: each pose (N) solved by :func:`solve`
    from the previous solution (arms with at most 6 joints: moved on by the last step once
    two in a row converged); ``postures`` (N, n), or (0, n) for each start's own.

    Returns:
        (q (N, n), converged (N,), position errors (N,), rotation errors (N,), iterations).
    """
    n_poses, n = len(positions), len(q_init)
    qs, ok = np.zeros((n_poses, n)), np.zeros(n_poses, dtype=np.bool_)
    e_p, e_r = np.zeros(n_poses), np.zeros(n_poses)
    q, total = q_init.copy(), 0
    for i in range(n_poses):
        start = q
        if n <= 6 and i >= 2 and ok[i - 1] and ok[i - 2]:
            start = 2.0 * qs[i - 1] - qs[i - 2]
        start = np.minimum(np.maximum(start, lower), upper)
        posture = postures[i] if len(postures) else start.copy()
        verdict, q, e_p[i], e_r[i], it = solve(kinds, placements, axes, ee, positions[i],
                                               rotations[i], start, posture, lower, upper,
                                               params, max_iterations)  # fmt: skip
        qs[i], ok[i] = q, verdict in (CONVERGED, ORIENTATION_LIMITED)
        total += it
    return qs, ok, e_p, e_r, total
