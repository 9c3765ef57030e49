"""The approach in joint space: IK along the Cartesian approach, ending on the reference.

The approach poses are solved by damped least-squares IK, warm-started from the current
joints and each from the previous solution, with the nullspace posture blended from the
current joints to the reference's recorded joints at the junction. The last waypoint *is*
the recorded junction configuration, so the reference's recorded joint actions after it
stay valid; the IK solution there measures how well the two meet (``end_gap``).

Over the last ``blend_length`` metres of the approach the joints are blended (smoothstep
weight, 0 at that distance, 1 at the junction) from the IK solutions onto the reference's
joint tangent line ``q_junction - d * end_tangent`` (d: the EE path length left), and the
nullspace postures likewise, so the approach enters the junction moving the joints the way
the recorded commands leave it. Without this, a redundant arm's IK posture (or a 5-joint
arm's orientation) arrives from another joint direction and the junction has an
acceleration spike (the joint checks reject it). The EE leaves the Cartesian approach
there by second order in d, the more so on a short arm; with ``blend_tolerance`` the blend
is shortened (halved, at most three times) until FK of every blended waypoint lies within
that distance of its approach pose, and it is dropped when none does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError
from rrs.core.ik import DEFAULT_IK, IKConfig, IKPathResult, solve_ik_path
from rrs.core.robot import RobotModel


@dataclass(frozen=True)
class JointApproach:
    """Joint waypoints of the approach.

    Attributes:
        joints: Shape (N + 1, n), rad: the current joints, IK solutions, the junction joints.
        ik: The IK along the interior and last poses.
        end_gap: Largest |q_IK - q_junction| at the last pose, rad.
        max_step: Largest joint change between consecutive waypoints, rad.
        blend: Weight (N + 1,) of the reference's tangent line in ``joints`` (None: no
            blend).
    """

    joints: NDArray[np.float64]
    ik: IKPathResult
    end_gap: float
    max_step: float
    blend: NDArray[np.float64] | None = None

    @property
    def converged(self) -> bool:
        """Whether every IK solve met its tolerances."""
        return self.ik.all_converged


def joint_approach(
    robot: RobotModel,
    positions: NDArray[np.float64],
    quats: NDArray[np.float64],
    q_current: NDArray[np.float64],
    q_junction: NDArray[np.float64],
    *,
    config: IKConfig = DEFAULT_IK,
    end_tangent: NDArray[np.float64] | None = None,
    blend_length: float = 0.0,
    blend_tolerance: float | None = None,
) -> JointApproach:
    """Joint waypoints along an approach.

    Args:
        robot: The arm.
        positions: Approach EE positions, shape (N + 1, 3), m; the first is the current EE.
        quats: Approach EE orientations, shape (N + 1, 4), (x, y, z, w).
        q_current: Current joints, shape (n,), rad.
        q_junction: The reference's recorded joints at the junction, shape (n,), rad.
        config: IK options.
        end_tangent: The reference's joint tangent at the junction, dq/ds, shape (n,),
            rad per metre of EE path; None: no blend.
        blend_length: EE path length before the junction over which the joints are
            blended onto the tangent line, m (0: no blend).
        blend_tolerance: Largest distance of FK of a blended waypoint from its approach
            position, m; None: the blend is kept whatever it costs.
    """
    p, q = np.asarray(positions, dtype=float), np.asarray(quats, dtype=float)
    qc, qj = np.asarray(q_current, dtype=float), np.asarray(q_junction, dtype=float)
    if len(p) < 2 or qc.shape != (robot.nq,) or qj.shape != (robot.nq,):
        raise ConfigError(f"need >= 2 poses and joints of shape ({robot.nq},)")
    u = np.linspace(0.0, 1.0, len(p))[1:, None]
    postures = (1.0 - u) * qc + u * qj
    blend = None
    if end_tangent is not None and blend_length > 0.0:
        blend, line = _tangent_blend(p, qj, np.asarray(end_tangent, dtype=float), blend_length)
        postures = (1.0 - blend[1:, None]) * postures + blend[1:, None] * line[1:]
    ik = solve_ik_path(robot, p[1:], q[1:], qc, config=config, postures=postures)
    joints = np.vstack([qc, ik.q[:-1], qj])
    if blend is not None and end_tangent is not None:
        joints, blend = _bounded_blend(robot, joints, p, qj, np.asarray(end_tangent, dtype=float),
                                       blend_length, blend_tolerance)  # fmt: skip
    return JointApproach(
        joints=joints,
        ik=ik,
        end_gap=float(np.max(np.abs(ik.q[-1] - qj))),
        max_step=float(np.max(np.abs(np.diff(joints, axis=0)))),
        blend=blend,
    )


def _bounded_blend(robot: RobotModel, solved: NDArray[np.float64],
                   positions: NDArray[np.float64], q_junction: NDArray[np.float64],
                   tangent: NDArray[np.float64], length: float, tolerance: float | None,
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:  # fmt: skip
    """The IK solutions blended onto the tangent line over ``length``, halved (at most three
    times) while FK leaves the approach by more than ``tolerance``; (solutions, None) when
    no length holds."""
    for shrink in range(4):
        weight, line = _tangent_blend(positions, q_junction, tangent, length / 2**shrink)
        joints = (1.0 - weight[:, None]) * solved + weight[:, None] * line
        joints[-1] = q_junction
        if tolerance is None or _deviation(robot, joints, positions) <= tolerance:
            return joints, weight
    return solved, None


def _deviation(robot: RobotModel, joints: NDArray[np.float64],
               positions: NDArray[np.float64]) -> float:  # fmt: skip
    """Largest distance (m) of FK of the joint waypoints from their approach positions."""
    return max(float(np.linalg.norm(robot.fk_se3(qi)[0] - pi))
               for qi, pi in zip(joints, positions, strict=True))  # fmt: skip


def _tangent_blend(
    positions: NDArray[np.float64], q_junction: NDArray[np.float64],
    tangent: NDArray[np.float64], length: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # fmt: skip
    """Smoothstep weights (N + 1,) and the tangent line's joints (N + 1, n) per waypoint."""
    if tangent.shape != q_junction.shape or not np.isfinite(tangent).all():
        raise ConfigError(f"end_tangent must be a finite ({len(q_junction)},) array")
    seg = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    left = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])  # EE path left, m
    length = min(length, float(left[0]))  # a shorter approach blends from its start
    x = np.clip(1.0 - left / max(length, 1e-12), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x), q_junction - left[:, None] * tangent
