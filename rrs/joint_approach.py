"""The approach in joint space: IK along the Cartesian approach, ending on the reference.

The approach poses are solved by damped least-squares IK, warm-started from the current
joints and each from the previous solution, with the nullspace posture blended from the
current joints to the reference's recorded joints at the junction. The last waypoint *is*
the recorded junction configuration, so the reference's recorded joint actions after it
stay valid; the IK solution there measures how well the two meet (``end_gap``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.errors import ConfigError
from rrs.ik import DEFAULT_IK, IKConfig, IKPathResult, solve_ik_path
from rrs.robot import RobotModel


@dataclass(frozen=True)
class JointApproach:
    """Joint waypoints of the approach.

    Attributes:
        joints: Shape (N + 1, n), rad: the current joints, IK solutions, the junction joints.
        ik: The IK along the interior and last poses.
        end_gap: Largest |q_IK - q_junction| at the last pose, rad.
        max_step: Largest joint change between consecutive waypoints, rad.
    """

    joints: NDArray[np.float64]
    ik: IKPathResult
    end_gap: float
    max_step: float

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
) -> JointApproach:
    """Joint waypoints along an approach.

    Args:
        robot: The arm.
        positions: Approach EE positions, shape (N + 1, 3), m; the first is the current EE.
        quats: Approach EE orientations, shape (N + 1, 4), (x, y, z, w).
        q_current: Current joints, shape (n,), rad.
        q_junction: The reference's recorded joints at the junction, shape (n,), rad.
        config: IK options.
    """
    p, q = np.asarray(positions, dtype=float), np.asarray(quats, dtype=float)
    qc, qj = np.asarray(q_current, dtype=float), np.asarray(q_junction, dtype=float)
    if len(p) < 2 or qc.shape != (robot.nq,) or qj.shape != (robot.nq,):
        raise ConfigError(f"need >= 2 poses and joints of shape ({robot.nq},)")
    u = np.linspace(0.0, 1.0, len(p))[1:, None]
    postures = (1.0 - u) * qc + u * qj
    ik = solve_ik_path(robot, p[1:], q[1:], qc, config=config, postures=postures)
    joints = np.vstack([qc, ik.q[:-1], qj])
    return JointApproach(
        joints=joints,
        ik=ik,
        end_gap=float(np.max(np.abs(ik.q[-1] - qj))),
        max_step=float(np.max(np.abs(np.diff(joints, axis=0)))),
    )
