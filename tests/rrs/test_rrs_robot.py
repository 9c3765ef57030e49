"""Panda kinematics from example-robot-data's URDF through pinocchio."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rrs.core.errors import ConfigError
from rrs.core.robot import PANDA_HOME, RobotModel, panda_package_dir, panda_urdf_path


@pytest.fixture(scope="module")
def panda() -> RobotModel:
    return RobotModel.panda()


def test_urdf_path_and_package_dir_resolve_meshes() -> None:
    urdf = panda_urdf_path()
    text = urdf.read_text()
    assert "panda_hand_tcp" in text
    uri = "package://example-robot-data/robots/panda_description/meshes/visual/link0.dae"
    assert uri in text
    assert (panda_package_dir() / uri.removeprefix("package://")).is_file()


def test_arm_joints_and_limits_match_urdf(panda: RobotModel) -> None:
    assert panda.nq == 7
    assert panda.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    np.testing.assert_allclose(panda.limits.lower[3], -3.0718)
    np.testing.assert_allclose(panda.limits.upper[3], -0.0698)
    np.testing.assert_allclose(panda.limits.velocity, [2.175] * 4 + [2.61] * 3)
    assert panda.within_limits(np.array(PANDA_HOME))


def test_tcp_is_0_1034_along_hand_z(panda: RobotModel) -> None:
    q = np.array(PANDA_HOME) + 0.1
    p_tcp, r_tcp = panda.fk_se3(q)
    hand = panda.data.oMf[panda.model.getFrameId("panda_hand")]
    np.testing.assert_allclose(p_tcp, hand.translation + hand.rotation @ [0, 0, 0.1034], atol=1e-12)
    np.testing.assert_allclose(r_tcp, hand.rotation, atol=1e-12)


def test_fk_quaternion_is_xyzw_of_the_rotation(panda: RobotModel) -> None:
    q = np.array(PANDA_HOME)
    _, quat = panda.fk(q)
    _, rot = panda.fk_se3(q)
    np.testing.assert_allclose(Rotation.from_quat(quat).as_matrix(), rot, atol=1e-12)
    # home: gripper pointing down, i.e. TCP z axis along -base z
    np.testing.assert_allclose(rot[:, 2], [0, 0, -1], atol=1e-3)


def test_jacobian_matches_finite_differences(panda: RobotModel) -> None:
    q = np.array(PANDA_HOME) + np.linspace(-0.2, 0.2, 7)
    jac = panda.jacobian(q)
    p0, r0 = panda.fk_se3(q)
    eps = 1e-6
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = eps
        p1, r1 = panda.fk_se3(q + dq)
        np.testing.assert_allclose((p1 - p0) / eps, jac[:3, j], atol=1e-5)
        w = Rotation.from_matrix(r1 @ r0.T).as_rotvec() / eps
        np.testing.assert_allclose(w, jac[3:, j], atol=1e-5)


def test_bad_inputs_raise_config_error(panda: RobotModel) -> None:
    with pytest.raises(ConfigError, match="shape"):
        panda.fk(np.zeros(9))
    with pytest.raises(ConfigError, match="not a frame"):
        RobotModel.from_urdf(panda_urdf_path(), ee_frame="no_such_frame")
