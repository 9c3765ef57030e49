"""The compiled chain kinematics against pinocchio's FK, Jacobian and log3."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from rrs.core.chain import fk_jacobian, log3
from rrs.core.ik import IKConfig, solve_ik
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS


@pytest.mark.parametrize("arm", ["panda", "so101"])
def test_fk_and_jacobian_equal_pinocchio(arm: str) -> None:
    robot = RobotModel.from_spec(PRESETS[arm])
    chain = robot.chain
    assert chain is not None
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(robot.limits.lower, robot.limits.upper)
        p, r, jac = fk_jacobian(chain.kinds, chain.placements, chain.axes, chain.ee, q)
        np.testing.assert_allclose(jac, robot.jacobian(q), atol=1e-12)
        p_ref, r_ref = robot.ee_placement()
        np.testing.assert_allclose(p, p_ref, atol=1e-12)
        np.testing.assert_allclose(r, r_ref, atol=1e-12)


def test_log3_equals_pinocchio_including_near_pi() -> None:
    rng = np.random.default_rng(1)
    axes = rng.normal(size=(60, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([rng.uniform(0, np.pi, 30), [0.0, 1e-9, 1e-5, 2e-4], np.pi - np.array(
        [1e-2, 2e-3, 5e-4, 1e-4, 1e-6, 1e-9, 0.0]), rng.uniform(3.0, np.pi, 19)])  # fmt: skip
    for axis, angle in zip(axes, angles, strict=True):
        r = Rotation.from_rotvec(angle * axis).as_matrix()
        ref = pin.log3(r)
        got = log3(r)
        if angle > np.pi - 1e-6:  # the two signs name the same rotation at pi
            np.testing.assert_allclose(Rotation.from_rotvec(got).as_matrix(), r, atol=1e-9)
            assert np.linalg.norm(got) == pytest.approx(np.linalg.norm(ref), abs=1e-9)
        else:
            np.testing.assert_allclose(got, ref, atol=1e-9)


@pytest.mark.parametrize("arm", ["panda", "so101"])
def test_compiled_solve_equals_the_pinocchio_loop(arm: str) -> None:
    """The same solves with the chain as with pinocchio's kinematics (the chain removed)."""
    robot = RobotModel.from_spec(PRESETS[arm])
    plain = RobotModel.from_spec(PRESETS[arm])
    plain.chain = None
    rng = np.random.default_rng(2)
    mid = (robot.limits.lower + robot.limits.upper) / 2
    for _ in range(15):
        q_goal = mid + rng.uniform(-0.5, 0.5, robot.nq)
        pos, quat = robot.fk(q_goal)
        start = mid + rng.uniform(-0.5, 0.5, robot.nq)
        a = solve_ik(robot, pos, quat, start, config=IKConfig())
        b = solve_ik(plain, pos, quat, start, config=IKConfig())
        assert a.status is b.status and a.iterations == b.iterations
        np.testing.assert_allclose(a.q, b.q, atol=1e-9)
        assert a.rotation_error == pytest.approx(b.rotation_error, abs=1e-9)
