"""Damped least-squares IK round trips on the Panda."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rrs.core.ik import IKStatus, solve_ik, solve_ik_path
from rrs.core.robot import PANDA_HOME, RobotModel


@pytest.fixture(scope="module")
def panda() -> RobotModel:
    return RobotModel.panda()


def _pose_error(panda: RobotModel, q: np.ndarray, pos: np.ndarray, quat: np.ndarray):
    p, qq = panda.fk(q)
    rot = (Rotation.from_quat(quat) * Rotation.from_quat(qq).inv()).magnitude()
    return float(np.linalg.norm(p - pos)), float(rot)


def test_round_trip_random_configurations(panda: RobotModel) -> None:
    rng = np.random.default_rng(7)
    lo, hi = panda.limits.lower, panda.limits.upper
    for _ in range(25):
        q_true = lo + (hi - lo) * rng.uniform(0.15, 0.85, 7)
        pos, quat = panda.fk(q_true)
        q0 = np.clip(q_true + rng.normal(0.0, 0.25, 7), lo, hi)
        res = solve_ik(panda, pos, quat, q0)
        assert res.status is IKStatus.CONVERGED
        dp, dr = _pose_error(panda, res.q, pos, quat)
        assert dp < 1e-3 and dr < 1e-2
        assert res.position_error == pytest.approx(dp, abs=1e-9)
        assert panda.within_limits(res.q)


def test_path_warm_started_along_a_line(panda: RobotModel) -> None:
    q0 = np.array(PANDA_HOME)
    p0, quat0 = panda.fk(q0)
    targets = p0 + np.linspace(0, 1, 12)[:, None] * np.array([0.15, -0.2, -0.15])
    rots = Rotation.from_quat(quat0) * Rotation.from_rotvec(
        np.linspace(0, 1, 12)[:, None] * np.array([0.0, 0.0, 0.6])
    )
    res = solve_ik_path(panda, targets, rots.as_quat(), q0)
    assert res.all_converged
    for q, pos, quat in zip(res.q, targets, rots.as_quat(), strict=True):
        dp, dr = _pose_error(panda, q, pos, quat)
        assert dp < 1e-3 and dr < 1e-2
        assert panda.within_limits(q)
    # warm start keeps the path continuous: no joint jumps between waypoints
    assert np.max(np.abs(np.diff(res.q, axis=0))) < 0.3


def test_unreachable_target_is_a_status_inside_limits(panda: RobotModel) -> None:
    q0 = np.array(PANDA_HOME)
    _, quat = panda.fk(q0)
    res = solve_ik(panda, np.array([2.0, 0.0, 0.5]), quat, q0)
    assert res.status is IKStatus.MAX_ITERATIONS
    assert not res.converged
    assert res.position_error > 0.5
    assert panda.within_limits(res.q)
