"""EE-delta and joint-absolute action conversion."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from rrs.core.actions import (
    ee_delta_actions,
    gripper_command,
    integrate_ee_delta,
    joint_absolute_actions,
)

SPACE = ActionSpace()


def _poses(n: int, step: float) -> tuple[np.ndarray, np.ndarray]:
    s = np.arange(n + 1)[:, None]
    pos = 0.4 + s * np.array([step, -0.5 * step, 0.2 * step])
    rot = Rotation.from_rotvec(s * np.array([0.0, 0.05, 0.1])) * Rotation.from_euler("x", np.pi)
    return pos, rot.as_quat()


def test_libero_convention_and_round_trip() -> None:
    pos, quats = _poses(10, 0.01)
    conv = ee_delta_actions(pos, quats, SPACE.gripper_closed, space=SPACE)
    a = conv.actions
    assert a.shape == (10, 7)
    np.testing.assert_allclose(a[:, :3], np.diff(pos, axis=0) / 0.05)
    # rotation delta is R_{k+1} R_k^T in the base frame, over rot_scale
    np.testing.assert_allclose(a[:, 3:6], np.tile([0.0, 0.05, 0.1], (10, 1)) / 0.5, atol=1e-12)
    np.testing.assert_array_equal(a[:, 6], 1.0)
    assert not conv.saturation.saturated
    p2, q2 = integrate_ee_delta(pos[0], quats[0], a, space=SPACE)
    np.testing.assert_allclose(p2, pos, atol=1e-12)
    ang = (Rotation.from_quat(q2) * Rotation.from_quat(quats).inv()).magnitude()
    np.testing.assert_allclose(ang, 0.0, atol=1e-9)


def test_saturation_is_reported_not_clipped() -> None:
    pos, quats = _poses(5, 0.01)
    pos[3:] += [0.08, 0.0, 0.0]  # 9 cm in one step: 1.8 in action units
    conv = ee_delta_actions(pos, quats, -1.0, space=SPACE)
    assert conv.saturation.saturated
    np.testing.assert_array_equal(conv.saturation.steps, [2])
    assert conv.saturation.max_abs == np.max(np.abs(conv.actions[:, :6])) > 1.5
    assert conv.actions[2, 0] > 1.5  # unclipped


def test_gripper_and_joint_actions() -> None:
    assert gripper_command(True, SPACE) == 1.0
    assert gripper_command(False, SPACE) == -1.0
    q = np.arange(12.0).reshape(4, 3)
    a = joint_absolute_actions(q, 0.5)
    np.testing.assert_array_equal(a[:, :3], q[1:])
    np.testing.assert_array_equal(a[:, 3], 0.5)
