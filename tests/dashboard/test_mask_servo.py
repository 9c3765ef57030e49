"""The mask-servo stand-in: the pixel ray, the point under a mask, chunks toward it."""

from __future__ import annotations

import numpy as np
import pytest
from dashboard_helpers import down_camera

from dataset_tools.cameras import pixel_ray
from examples.mask_servo import MaskServo, ServoConfig, mask_point
from rrs.core.errors import ConfigError
from rrs.core.robot import RobotModel

HOME = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])


def test_the_centre_ray_points_down_and_an_offset_pixel_lands_where_it_should() -> None:
    cal = down_camera()
    origin, d = pixel_ray(cal, 32.0, 32.0)
    np.testing.assert_allclose(origin, (0.5, 0.0, 1.0))
    np.testing.assert_allclose(d, (0.0, 0.0, -1.0), atol=1e-12)
    mask = np.zeros((64, 64), bool)
    mask[40:44, 10:14] = True  # centroid pixel centre (12, 42): 20 px left, 10 px down
    p = mask_point(mask, cal, plane_z=0.2)
    # 0.8 m below the camera, 64 px focal: 20 px = 0.25 m along -x... camera x is world x
    np.testing.assert_allclose(p, (0.5 - 20 * 0.8 / 64, -10 * 0.8 / 64, 0.2), atol=1e-9)
    assert mask_point(np.zeros((64, 64)), cal, 0.2) is None


def test_chunks_head_for_the_point_above_the_target_at_the_servo_speed() -> None:
    kin = RobotModel.panda()
    cal = down_camera()
    servo = MaskServo({"agentview": cal}, kin, config=ServoConfig(speed=0.01, hover=0.05))
    mask = np.zeros((64, 64), bool)
    mask[40:44, 10:14] = True
    obs = {"observation.state": np.append(HOME, 0.08)}
    out = servo.predict(obs, "grasp", {"agentview": mask})
    tcp = kin.fk(HOME)[0]
    goal = mask_point(mask, cal, 0.02) + (0, 0, 0.05)
    steps = out.chunk[:, :3] * servo.space.pos_scale
    assert np.linalg.norm(steps, axis=1).max() <= 0.01 + 1e-9
    after = tcp + steps.sum(axis=0)
    closer = np.linalg.norm(tcp - goal) - np.linalg.norm(after - goal)
    assert closer == pytest.approx(0.16, abs=1e-6)  # 16 steps of 1 cm straight at it
    np.testing.assert_allclose(out.plan[-1], mask_point(mask, cal, 0.02))
    assert out.completion == 0.0 and servo.progress(obs, "grasp", {}) == 0.0
    held = servo.predict(obs, "grasp", {})  # no mask: hold still
    assert not held.chunk[:, :6].any()


def test_a_camera_on_the_arm_alone_is_refused() -> None:
    cal = {**down_camera(), "mount": "panda_hand_tcp"}
    with pytest.raises(ConfigError, match="no camera fixed to the base"):
        MaskServo({"wrist": cal}, RobotModel.panda())
