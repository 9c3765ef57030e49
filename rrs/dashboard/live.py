"""What the Act page and ``rrs run`` drive: a robot, a policy, a registry and the live runner.

:func:`open_live` builds it from an :class:`~rrs.dashboard.config.ActConfig`: the embedded
scene as a lerobot robot (:class:`examples.sim_robot.SimRobot`) at a seeded layout and task
or at a split's episode, the policy (a RAIN checkpoint, checked against the robot's
cameras, state and action space, or the mask-servo stand-in), the environment over the
robot (:class:`examples.robot_env.RobotEnv`) and a :class:`rain_model.live_runner.LiveRunner`
on the registry. A real arm would replace only the robot (docs/lerobot-robot.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from annotators.box_follower import BoxFollower
from annotators.point_prompt import PointFollower
from dataset_tools.rain_meta import ActionSpace
from dataset_tools.subtask_spec import SubtaskSpec
from examples.cameras import camera_calibration
from examples.demo_rig import get_rig
from examples.mask_servo import MaskServo
from examples.robot_env import RobotEnv, sim_target_masks
from examples.sim_robot import SimRobot, SimRobotConfig
from examples.tasks import Layout, make_task
from rain_model.live_runner import LiveRunner
from rrs.core.errors import ConfigError, choice_error
from rrs.core.robot import RobotModel
from rrs.dashboard.config import ActConfig


@dataclass
class Live:
    """An opened Act loop.

    Attributes:
        config: What was opened.
        robot: The connected robot.
        env: The environment over it.
        policy: The predictor.
        runner: The live runner on ``registry``.
        registry: The ordered subtasks.
        instruction: The task's words.
        layout: Where the objects stand (for reset).
        calibration: Camera name -> calibration (``examples.cameras``) at the image size.
        click_tracker: The box-prompted tracker of clicks (SAM 2), or ``None`` (OpenCV).
    """

    config: ActConfig
    robot: SimRobot
    env: RobotEnv
    policy: Any
    runner: LiveRunner
    registry: tuple[SubtaskSpec, ...]
    instruction: str
    layout: Layout
    calibration: dict[str, dict[str, Any]]
    click_tracker: Any = None

    def follow(self, view: str, click: tuple[int, int]) -> Any:
        """A follower of the object at pixel ``click`` of ``view`` in the last observation
        (raises :class:`annotators.point_prompt.PromptError` on the background)."""
        image = self.env.raw[view]
        if self.click_tracker is None:
            return PointFollower.start(image, view, click)
        return BoxFollower.start(image, view, click, self.click_tracker)

    def reset(self) -> None:
        """The layout again, the arm at home, the first subtask (retargets dropped)."""
        self.robot.reset(self.layout)
        self.env.reset()
        self.runner = LiveRunner(self.policy, self.registry, deploy=self.runner.deploy)
        if hasattr(self.policy, "generator"):
            self.policy.generator.manual_seed(self.config.seed)

    def close(self) -> None:
        """Disconnect the robot."""
        self.robot.disconnect()


def _episode(cfg: ActConfig) -> tuple[Layout, tuple[SubtaskSpec, ...], str]:
    """Layout, registry and instruction: a split's episode or a seeded draw."""
    rig = get_rig(cfg.robot)
    if cfg.split is not None:
        from examples.evaluation.splits import load_split

        if cfg.robot != "panda":
            raise ConfigError("--split episodes are Panda layouts; use --robot panda or --seed")
        split = load_split(cfg.split)
        if cfg.episode >= len(split.episodes):
            raise ConfigError(f"episode={cfg.episode}: split {split.name!r} has "
                              f"{len(split.episodes)} episodes (0..{len(split.episodes) - 1})")
        ep = split.episodes[cfg.episode]
        return ep.layout, tuple(ep.registry), ep.instruction
    if cfg.family not in rig.families:
        raise choice_error("family", cfg.family, rig.families)
    rng = np.random.default_rng(cfg.seed)
    layout = rig.sample_layout(rng)
    task = make_task(cfg.family, rng)
    return layout, tuple(task.subtasks), task.instruction


def _rain_policy(cfg: ActConfig, robot: SimRobot) -> tuple[Any, ActionSpace]:
    from rain_model.policy import RainPolicy

    if not cfg.checkpoint:
        raise ConfigError("--policy rain needs a checkpoint: pass --checkpoint DIR (a directory "
                          "of rrs train --out), or --policy mask-servo")  # fmt: skip
    if not Path(cfg.checkpoint).is_dir():
        raise ConfigError(f"checkpoint {cfg.checkpoint}: no such directory; pass a directory "
                          "written by rrs train --out")  # fmt: skip
    import torch

    torch.set_num_threads(cfg.torch_threads)
    policy = RainPolicy.from_pretrained(cfg.checkpoint, seed=cfg.seed)
    mc = policy.config.model
    missing = [v for v in mc.views if v not in robot.cameras]
    if missing:
        raise ConfigError(f"checkpoint {cfg.checkpoint} reads cameras {list(mc.views)}; the "
                          f"{cfg.robot} scene has {list(robot.cameras)}: pick the robot it "
                          "was trained on (--robot)")  # fmt: skip
    if mc.state_dim != len(robot.motors):
        raise ConfigError(f"checkpoint {cfg.checkpoint} reads a state of {mc.state_dim}; the "
                          f"{cfg.robot} has {len(robot.motors)} motors (--robot)")  # fmt: skip
    return policy, mc.action_space


def open_live(cfg: ActConfig) -> Live:
    """Build and connect everything of ``cfg`` (call from the thread that will drive it:
    the simulator's GL contexts belong to it)."""
    layout, registry, instruction = _episode(cfg)
    robot = SimRobot(SimRobotConfig(robot=cfg.robot, resolution=cfg.resolution))
    robot.connect()
    try:
        robot.reset(layout)
        rig = robot.rig
        calib = camera_calibration(robot.sim, cfg.resolution, robot.cameras, rig.ee_body)
        kin = RobotModel.panda() if cfg.robot == "panda" else RobotModel.from_spec(rig.robot)
        deploy = None
        if cfg.policy == "mask-servo":
            policy: Any = MaskServo(calib, kin)
            space = policy.space
        else:
            policy, space = _rain_policy(cfg, robot)
            deploy = policy.config.deploy
        unit = np.pi / 180 if rig.robot.joint_units == "deg" else 1.0
        env = RobotEnv(robot, space, sim_target_masks(robot), kinematics=kin, joint_unit=unit,
                       gripper=(rig.robot.gripper_open, rig.robot.gripper_closed))  # fmt: skip
        runner = LiveRunner(policy, registry, deploy=deploy)
        clicks = None
        if cfg.click_masks == "sam2":
            from annotators.masks_sam2 import Sam2Tracker

            clicks = Sam2Tracker(Path(str(cfg.sam2_path)))
    except BaseException:
        robot.disconnect()
        raise
    return Live(cfg, robot, env, policy, runner, registry, instruction, layout, calib, clicks)
