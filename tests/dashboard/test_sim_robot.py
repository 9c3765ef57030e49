"""The embedded scene behind lerobot's Robot interface, and the environment over it."""

from __future__ import annotations

import numpy as np
import pytest
from lerobot.robots import Robot

from dataset_tools.rain_meta import ActionSpace
from dataset_tools.subtask_spec import SubtaskSpec
from examples import scene
from examples.controller import EEDeltaController
from examples.robot_env import RobotEnv, sim_target_masks
from examples.sim import TabletopSim
from examples.sim_robot import SimRobot, SimRobotConfig
from examples.tasks import sample_layout
from rrs.core.errors import ConfigError, RainError
from rrs.core.robot import RobotModel

pytestmark = pytest.mark.slow  # renders


@pytest.fixture(scope="module")
def panda():
    robot = SimRobot(SimRobotConfig(robot="panda", resolution=64))
    robot.connect()
    yield robot
    robot.disconnect()


def test_features_are_lerobots_and_the_observation_has_them(panda: SimRobot) -> None:
    assert isinstance(panda, Robot) and panda.is_connected and panda.is_calibrated
    obs = panda.get_observation()
    assert set(obs) == set(panda.observation_features)
    assert list(panda.action_features) == [f"panda_joint{i}.pos" for i in range(1, 8)] + [
        "gripper_width.pos"]
    assert obs["agentview"].shape == (64, 64, 3) and obs["agentview"].dtype == np.uint8
    assert obs["gripper_width.pos"] == pytest.approx(0.08, abs=1e-3)  # open, m


def test_send_action_reaches_joint_targets_and_closes_the_gripper(panda: SimRobot) -> None:
    panda.reset(sample_layout(np.random.default_rng(1)))
    obs = panda.get_observation()
    action = {m: obs[m] for m in panda.motors}
    action["panda_joint1.pos"] += 0.3
    action["gripper_width.pos"] = 0.0
    for _ in range(25):
        sent = panda.send_action(action)
    obs = panda.get_observation()
    assert sent == pytest.approx(action)
    assert obs["panda_joint1.pos"] == pytest.approx(action["panda_joint1.pos"], abs=0.01)
    assert obs["gripper_width.pos"] < 0.01
    with pytest.raises(ConfigError, match="lacks"):
        panda.send_action({"panda_joint1.pos": 0.0})


def test_so101_speaks_lerobots_so_follower_names_and_units() -> None:
    robot = SimRobot(SimRobotConfig(robot="so101", resolution=32))
    with pytest.raises(RainError, match="not connected"):
        robot.get_observation()
    robot.connect()
    try:
        names = ["shoulder_pan.pos", "shoulder_lift.pos", "elbow_flex.pos", "wrist_flex.pos",
                 "wrist_roll.pos", "gripper.pos"]  # fmt: skip
        assert list(robot.action_features) == names
        obs = robot.get_observation()
        assert obs["shoulder_lift.pos"] == pytest.approx(np.rad2deg(-1.2), abs=0.5)  # degrees
        action = {m: obs[m] for m in robot.motors}
        action["shoulder_pan.pos"] = 20.0
        for _ in range(40):
            robot.send_action(action)
        assert robot.get_observation()["shoulder_pan.pos"] == pytest.approx(20.0, abs=1.0)
    finally:
        robot.disconnect()


def test_ee_deltas_through_the_robot_move_the_tcp_as_the_scenes_controller_does(
    panda: SimRobot,
) -> None:
    layout = sample_layout(np.random.default_rng(2))
    actions = [np.array([0.2, -0.1, -0.15, 0, 0, 0.1, -1.0])] * 20  # 1 cm, 0.5 cm, 0.75 cm
    with TabletopSim() as sim:
        sim.reset(layout)
        ctrl = EEDeltaController(sim)
        start = sim.ee_pose()[0]
        for a in actions:
            ctrl.step(a)
        reference = sim.ee_pose()[0]
    panda.reset(layout)
    env = RobotEnv(panda, ActionSpace(), sim_target_masks(panda), kinematics=RobotModel.panda())
    for a in actions:
        env.step(a)
    moved = panda.tcp_position()
    assert np.linalg.norm(reference - start) > 0.2
    np.testing.assert_allclose(moved, reference, atol=0.005)


def test_target_masks_are_the_segmentation_of_the_target(panda: SimRobot) -> None:
    panda.reset(sample_layout(np.random.default_rng(0)))
    env = RobotEnv(panda, ActionSpace(), sim_target_masks(panda), kinematics=RobotModel.panda())
    obs = env.observe()
    assert obs["observation.state"].shape == (8,) and not env.stale
    masks = env.target_masks(SubtaskSpec("grasp", "red_cube"))
    ids = panda.instances("agentview")
    np.testing.assert_array_equal(masks["agentview"] > 0, ids == scene.INSTANCE_IDS["red_cube"])
    assert masks["agentview"].sum() > 3
    env.step(np.zeros(7))
    assert env.stale
