"""IK of a 5-joint arm (SO-101): position exact, orientation as far as the arm allows."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rrs.core.ik import IKConfig, IKStatus, solve_ik
from rrs.core.ik_priority import priority_step
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS


@pytest.fixture(scope="module")
def so101() -> RobotModel:
    return RobotModel.from_spec(PRESETS["so101"])


def _rot_err(robot: RobotModel, q: np.ndarray, quat: np.ndarray) -> float:
    return float((Rotation.from_quat(quat) * Rotation.from_quat(robot.fk(q)[1]).inv()).magnitude())


def test_reachable_poses_are_solved_exactly(so101: RobotModel) -> None:
    rng = np.random.default_rng(3)
    lo, hi = so101.limits.lower, so101.limits.upper
    for _ in range(20):
        q_true = lo + (hi - lo) * rng.uniform(0.2, 0.8, 5)
        pos, quat = so101.fk(q_true)
        res = solve_ik(so101, pos, quat, np.clip(q_true + rng.normal(0, 0.2, 5), lo, hi))
        assert res.status is IKStatus.CONVERGED and res.exact
        assert np.linalg.norm(so101.fk(res.q)[0] - pos) < 1e-4
        assert _rot_err(so101, res.q, quat) < 1e-3


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_unreachable_orientation_keeps_position_and_reports_the_residual(
    so101: RobotModel, axis: int
) -> None:
    """A reachable pose tilted by 0.3 rad: the position is met to 1e-4 m, the reported
    residual is the true rotation error, below the tilt, and a local minimum: no other
    configuration that holds the position (position-only solves from perturbed starts)
    gets closer to the target orientation."""
    q_true = np.array([0.3, 0.2, 0.3, 0.5, 0.2])
    pos, quat0 = so101.fk(q_true)
    tilt = np.zeros(3)
    tilt[axis] = 0.3
    quat = (Rotation.from_rotvec(tilt) * Rotation.from_quat(quat0)).as_quat()
    res = solve_ik(so101, pos, quat, q_true)
    assert res.converged and res.status is IKStatus.ORIENTATION_LIMITED and not res.exact
    assert np.linalg.norm(so101.fk(res.q)[0] - pos) < 1e-4
    assert res.rotation_error == pytest.approx(_rot_err(so101, res.q, quat), abs=1e-9)
    assert res.rotation_error < 0.3
    rng = np.random.default_rng(axis)
    pos_only = IKConfig(rotation_tolerance=10.0)  # any orientation: position only
    for _ in range(10):
        start = res.q + rng.normal(0.0, 0.05, 5)
        other = solve_ik(so101, pos, quat0, start, config=pos_only)
        assert other.converged
        assert _rot_err(so101, other.q, quat) >= res.rotation_error - 1e-4


def test_priority_step_moves_the_position_first() -> None:
    """For a random (6, 5) Jacobian the step solves the
    position rows exactly (up to damping) and uses only their nullspace for rotation."""
    rng = np.random.default_rng(0)
    jac = rng.normal(size=(6, 5))
    dp, dr = np.array([0.01, -0.02, 0.005]), np.array([0.1, 0.0, -0.2])
    step = priority_step(jac, dp, dr, damping=1e-6, rotation_weight=0.5)
    assert np.allclose(jac[:3] @ step.dq, dp, atol=1e-8)
    # the rotation part is the best the 2-d position nullspace allows
    null = np.linalg.svd(jac[:3])[2][3:].T  # (5, 2) basis
    best = null @ np.linalg.lstsq(jac[3:] @ null, dr - jac[3:] @ np.linalg.pinv(jac[:3]) @ dp,
                                  rcond=None)[0]  # fmt: skip
    assert np.linalg.norm(jac[3:] @ step.dq - dr) == pytest.approx(
        np.linalg.norm(jac[3:] @ (np.linalg.pinv(jac[:3]) @ dp + best) - dr), rel=1e-4)
