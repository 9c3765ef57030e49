"""Scripted motion primitives: Cartesian lines -> pinocchio IK waypoints -> TOPP-RA joint paths.

A :class:`JointMotion` is a stream of joint targets and velocity feed-forward sampled at
the physics rate, padded to a whole number of dataset frames so that gripper events fall
on frame boundaries.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core.errors import RainError
from rrs.core.ik import IKConfig, solve_ik_path
from rrs.core.orientation import angle_between, slerp
from rrs.core.robot import RobotModel
from rrs.core.timing import JointLimitsVA, time_joint_path

#: Top-down grasp orientation at yaw 0: the hand's z axis points down, fingers close along y.
TOP_DOWN = Rotation.from_euler("x", np.pi)


class MotionError(RainError):
    """A scripted motion could not be planned (IK miss or timing failure)."""


def top_down(yaw: float) -> NDArray[np.float64]:
    """Quaternion (x, y, z, w) of the top-down hand rotated by ``yaw`` (rad) about world z."""
    return np.asarray((Rotation.from_euler("z", yaw) * TOP_DOWN).as_quat())


@dataclass(frozen=True)
class JointMotion:
    """Joint targets ``q`` (T, 7) rad and feed-forward ``qd`` (T, 7) rad/s at the physics rate."""

    q: NDArray[np.float64]
    qd: NDArray[np.float64]

    @staticmethod
    def hold(q: NDArray[np.float64], steps: int) -> JointMotion:
        """Stay at ``q`` for ``steps`` physics steps."""
        return JointMotion(np.tile(q, (steps, 1)), np.zeros((steps, len(q))))

    def padded(self, multiple: int) -> JointMotion:
        """Extend with a hold at the last target to a length that is a multiple of ``multiple``."""
        extra = (-len(self.q)) % multiple
        if extra == 0:
            return self
        tail = JointMotion.hold(self.q[-1], extra)
        return JointMotion(np.vstack([self.q, tail.q]), np.vstack([self.qd, tail.qd]))


@dataclass(frozen=True)
class MotionPlanner:
    """Plans straight-line EE motions for the scripted demonstrator.

    Attributes:
        robot: Kinematics (pinocchio) of the arm.
        rate: Physics rate the motion is sampled at, Hz.
        speed_scale: Fraction of the joint velocity limits used for free-space moves.
        accel_scale: Fraction of the joint acceleration limits.
        step: Spacing of the IK waypoints along a line, m.
        posture: Nullspace posture the IK is pulled toward, (7,) rad.
    """

    robot: RobotModel
    rate: float
    posture: NDArray[np.float64]
    speed_scale: float = 0.35
    accel_scale: float = 0.25
    step: float = 0.02

    def line(
        self,
        q0: NDArray[np.float64],
        target_pos: NDArray[np.float64],
        target_quat: NDArray[np.float64],
        *,
        slow: float = 1.0,
    ) -> JointMotion:
        """Move the EE on a straight line (with slerped orientation) from FK(q0) to a pose.

        Args:
            q0: Current joint targets (7,), rad.
            target_pos: Goal EE position (3,), m.
            target_quat: Goal EE orientation (x, y, z, w).
            slow: Extra factor (<= 1) on the speed and acceleration limits (contact phases).

        Raises:
            MotionError: When IK misses a waypoint or the timing fails.
        """
        p0, quat0 = self.robot.fk(q0)
        dist = float(np.linalg.norm(np.asarray(target_pos) - p0))
        angle = float(angle_between(quat0, target_quat))
        if dist < 1e-6 and angle < 1e-6:
            return JointMotion.hold(np.asarray(q0, dtype=float), 1)
        n = max(2, int(np.ceil(max(dist / self.step, angle / 0.1))) + 1)
        u = np.asarray(np.linspace(0.0, 1.0, n), dtype=np.float64)
        pos = p0 + u[:, None] * (np.asarray(target_pos) - p0)
        quats = slerp(quat0, target_quat, u)
        ik = solve_ik_path(self.robot, pos, quats, q0,
                           config=IKConfig(max_iterations=300),
                           postures=np.tile(self.posture, (n, 1)))  # fmt: skip
        if not ik.all_converged:
            bad = int(np.argmin(ik.converged))
            raise MotionError(f"IK failed at waypoint {bad} of a line to {np.round(target_pos, 3)}"
                              f" (error {ik.position_error[bad]:.4f} m)")  # fmt: skip
        waypoints = np.vstack([q0, ik.q[1:]])
        lim = self.robot.limits
        limits = JointLimitsVA(velocity=lim.velocity * self.speed_scale * slow,
                               acceleration=lim.acceleration * self.accel_scale * slow)  # fmt: skip
        timed = time_joint_path(waypoints, limits=limits, fps=self.rate)
        if not timed.ok:
            raise MotionError(f"timing failed ({timed.status.value}): {timed.reason}")
        return JointMotion(timed.positions, timed.velocities)
