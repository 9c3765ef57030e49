"""Damped least-squares inverse kinematics of the EE pose (position + orientation).

One iteration, with ``e = (p* - p, log(R* R^T))`` the pose error in base-frame axes and
``J`` the (6, n) EE Jacobian in the same axes (:meth:`rrs.core.robot.RobotModel.jacobian`)::

    dq = J^T (J J^T + lambda^2 I)^-1 W e  +  (I - J^+ J) k_post (q_post - q)

with ``J^+`` the undamped pseudo-inverse, so the posture term stays in the
nullspace; then ``dq`` is capped to ``max_step`` (inf-norm) and ``q + dq`` is clamped to the joint
limits. Joints resting on a limit whose step points outward are frozen (their Jacobian
columns zeroed) and the step recomputed, so the other joints take over the motion.

Arms with fewer than 6 joints (e.g. the 5-joint SO-101) take the task-priority step of
:mod:`rrs.core.ik_priority` instead: position is held exactly and orientation as far as the arm
allows. Such a solve ends :attr:`IKStatus.ORIENTATION_LIMITED` when the position is met
and the orientation cannot improve any more; ``rotation_error`` is then the residual.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core import ik_steps
from rrs.core._optional import require
from rrs.core.errors import ConfigError
from rrs.core.orientation import quat_matrix
from rrs.core.robot import RobotModel

#: Rotation (rad) a nullspace step must still achieve for the orientation to count as
#: improving (reduced arms).
ROTATION_STALL = ik_steps.ROTATION_STALL


class IKStatus(enum.Enum):
    """Outcome of an IK solve."""

    CONVERGED = "converged"
    #: Position met; the orientation is the closest the arm (fewer than 6 joints) reaches.
    ORIENTATION_LIMITED = "orientation_limited"
    MAX_ITERATIONS = "max_iterations"


@dataclass(frozen=True)
class IKConfig:
    """Options of the damped least-squares solver.

    Attributes:
        damping: lambda, the damping of the least-squares step.
        position_tolerance: Convergence threshold on the position error, m.
        rotation_tolerance: Convergence threshold on the rotation error, rad.
        max_iterations: Iteration budget per target.
        max_step: Largest joint change per iteration (inf-norm), rad.
        rotation_weight: Weight of the rotation rows relative to position (m per rad).
        posture_gain: Gain of the nullspace pull toward the posture configuration.
    """

    damping: float = 1e-2
    position_tolerance: float = 1e-4
    rotation_tolerance: float = 1e-3
    max_iterations: int = 200
    max_step: float = 0.3
    rotation_weight: float = 0.5
    posture_gain: float = 0.1

    def __post_init__(self) -> None:
        if self.damping < 0 or self.max_iterations < 1 or self.max_step <= 0:
            raise ConfigError(f"invalid IKConfig: {self}")
        if self.position_tolerance <= 0 or self.rotation_tolerance <= 0:
            raise ConfigError(f"IK tolerances must be positive: {self}")


#: :func:`rrs.core.ik_steps.iterate`'s verdicts as statuses.
_STATUS = {ik_steps.CONVERGED: IKStatus.CONVERGED,
           ik_steps.ORIENTATION_LIMITED: IKStatus.ORIENTATION_LIMITED}  # fmt: skip

#: The default solver options.
DEFAULT_IK = IKConfig()


@dataclass(frozen=True)
class IKResult:
    """Result of one IK solve.

    Attributes:
        status: Whether the tolerances were met.
        q: Final configuration, shape (n,), rad; always inside the joint limits.
        position_error: Final EE position error norm, m.
        rotation_error: Final EE rotation error angle, rad (for
            :attr:`IKStatus.ORIENTATION_LIMITED`: the residual the arm cannot remove).
        iterations: Iterations used.
    """

    status: IKStatus
    q: NDArray[np.float64]
    position_error: float
    rotation_error: float
    iterations: int

    @property
    def converged(self) -> bool:
        """Whether the solve met its goal: both tolerances, or (arms with fewer than 6
        joints) the position tolerance with the orientation at the arm's best."""
        return self.status in (IKStatus.CONVERGED, IKStatus.ORIENTATION_LIMITED)

    @property
    def exact(self) -> bool:
        """Whether both the position and the rotation tolerance were met."""
        return self.status is IKStatus.CONVERGED


def _rot_error(r_target: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vector of ``R* R^T`` (base-frame axes), rad."""
    return np.asarray(require("pinocchio").log3(r_target @ r.T))


def _params(config: IKConfig) -> NDArray[np.float64]:
    """The options :func:`rrs.core.ik_steps.iterate` reads, in its order."""
    return np.array([config.damping, config.rotation_weight, config.posture_gain,
                     config.position_tolerance, config.rotation_tolerance, config.max_step])


def solve_ik(
    robot: RobotModel,
    position: NDArray[np.float64],
    quat: NDArray[np.float64],
    q_init: NDArray[np.float64],
    *,
    config: IKConfig = IKConfig(),
    q_posture: NDArray[np.float64] | None = None,
) -> IKResult:
    """Solve for joints placing the EE at a pose, warm-started from ``q_init``.

    Args:
        robot: The arm.
        position: Target EE position (3,), m, base frame.
        quat: Target EE orientation (4,), (x, y, z, w), base frame.
        q_init: Warm start (nq,), rad; clamped into the limits first.
        config: Solver options.
        q_posture: Configuration (nq,) the nullspace term pulls toward; default ``q_init``.

    Returns:
        The :class:`IKResult`; a miss is a status, never an exception.
    """
    lim = robot.limits
    q = np.clip(np.asarray(q_init, dtype=float), lim.lower, lim.upper)
    posture = q.copy() if q_posture is None else np.ascontiguousarray(q_posture, dtype=float)
    p_target = np.ascontiguousarray(position, dtype=float).reshape(3)
    r_target = quat_matrix(quat)
    params = _params(config)
    chain = robot.chain
    if chain is not None:  # the whole solve compiled, kinematics included
        verdict, q, e_p, e_r, it = ik_steps.solve(
            chain.kinds, chain.placements, chain.axes, chain.ee, p_target, r_target, q, posture,
            lim.lower, lim.upper, params, config.max_iterations)  # fmt: skip
        return IKResult(_STATUS.get(verdict, IKStatus.MAX_ITERATIONS), q, e_p, e_r, it)
    stalled, verdict, e_p, e_r, it = False, ik_steps.STEP, 0.0, 0.0, 0
    for it in range(config.max_iterations + 1):
        jac = robot.jacobian(q)
        p, r = robot.ee_placement()
        verdict, q_next, e_p, e_r, stalled = ik_steps.iterate(
            jac, p_target - p, _rot_error(r_target, r), q, posture, lim.lower, lim.upper,
            stalled, it == config.max_iterations, params)  # fmt: skip
        if verdict != ik_steps.STEP:
            break
        q = q_next
    return IKResult(_STATUS.get(verdict, IKStatus.MAX_ITERATIONS), q, float(e_p), float(e_r), it)


@dataclass(frozen=True)
class IKPathResult:
    """IK along a sequence of poses.

    Attributes:
        q: Solutions, shape (N, nq), rad.
        converged: Per-pose flags, shape (N,): :attr:`IKResult.converged` of each solve.
        position_error: Per-pose position error, shape (N,), m.
        rotation_error: Per-pose rotation error (residual), shape (N,), rad.
        iterations: Total iterations over the path.
    """

    q: NDArray[np.float64]
    converged: NDArray[np.bool_]
    position_error: NDArray[np.float64]
    rotation_error: NDArray[np.float64]
    iterations: int

    @property
    def all_converged(self) -> bool:
        """Whether every pose met the tolerances."""
        return bool(self.converged.all())


def solve_ik_path(
    robot: RobotModel,
    positions: NDArray[np.float64],
    quats: NDArray[np.float64],
    q_init: NDArray[np.float64],
    *,
    config: IKConfig = IKConfig(),
    postures: NDArray[np.float64] | None = None,
) -> IKPathResult:
    """Solve IK along poses, warm-starting each from the previous solutions.

    Args:
        robot: The arm.
        positions: EE positions, shape (N, 3), m.
        quats: EE orientations, shape (N, 4), (x, y, z, w).
        q_init: Warm start of the first pose, shape (nq,), rad.
        config: Solver options.
        postures: Optional nullspace postures, shape (N, nq); default each warm start.
    """
    positions = np.asarray(positions, dtype=float)
    quats = np.asarray(quats, dtype=float)
    if positions.ndim != 2 or positions.shape[1] != 3 or quats.shape != (len(positions), 4):
        raise ConfigError(f"positions (N, 3) and quats (N, 4) expected, got "
                          f"{positions.shape} and {quats.shape}")  # fmt: skip
    if postures is not None and np.shape(postures) != (len(positions), robot.nq):
        raise ConfigError(f"postures must have shape ({len(positions)}, {robot.nq})")
    chain, lim = robot.chain, robot.limits
    if chain is not None:  # the whole path in one compiled call (the same warm starts)
        posts = np.zeros((0, robot.nq)) if postures is None else np.asarray(postures, float)
        qs, ok, ep, er, total = ik_steps.solve_path(
            chain.kinds, chain.placements, chain.axes, chain.ee, np.ascontiguousarray(positions),
            quat_matrix(quats),
            np.asarray(q_init, dtype=float), np.ascontiguousarray(posts), lim.lower, lim.upper,
            _params(config), config.max_iterations)  # fmt: skip
        return IKPathResult(qs, ok, ep, er, int(total))
    n = len(positions)
    qs = np.zeros((n, robot.nq))
    ok = np.zeros(n, dtype=bool)
    ep, er = np.zeros(n), np.zeros(n)
    q, total = np.asarray(q_init, dtype=float), 0
    for i in range(n):
        post = None if postures is None else postures[i]
        # An arm without redundancy (n <= 6) starts from the previous solution moved on by
        # the last step (the path is smooth: fewer iterations, the same solution within the
        # tolerances); a redundant one from the previous solution, since where it starts
        # picks the nullspace configuration.
        moved = robot.nq <= 6 and i >= 2 and ok[i - 1] and ok[i - 2]
        start = 2.0 * qs[i - 1] - qs[i - 2] if moved else q
        res = solve_ik(robot, positions[i], quats[i], start, config=config, q_posture=post)
        qs[i], ok[i], ep[i], er[i] = res.q, res.converged, res.position_error, res.rotation_error
        q, total = res.q, total + res.iterations
    return IKPathResult(qs, ok, ep, er, total)
