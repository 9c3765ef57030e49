"""A lerobot robot as the subtask runner's environment (:class:`rain_model.runner.RainEnv`).

:class:`RobotEnv` reads ``robot.get_observation()`` into the dataset's observation
(``observation.images.<camera>`` and ``observation.state``, the motors' values in
``action_features`` order) and turns each policy action into ``robot.send_action`` targets:

- a joint-absolute action (the motors' targets in dataset units) is sent as it is;
- an EE-delta action (LIBERO's convention, :class:`dataset_tools.rain_meta.ActionSpace`)
  moves a commanded TCP pose, kept within 2 cm / 0.2 rad of the measured one (as
  :class:`examples.controller.EEDeltaController` does), and damped least-squares IK of the
  arm's kinematics (:class:`rrs.core.robot.RobotModel`) gives the joint targets.

Target masks come from a function of the subtask and the raw observation: in the
simulator the segmentation of the target (:func:`sim_target_masks`), on a real arm a
tracker's or a click's (the dashboard retargets subtasks itself).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from dataset_tools.subtask_spec import SubtaskSpec
from examples.controller import EE_IK, next_command
from examples.scene import HOME_Q, INSTANCE_IDS
from rrs.core.errors import ConfigError, choice_error
from rrs.core.ik import solve_ik
from rrs.core.robot import RobotModel

IMAGE_PREFIX = "observation.images."
#: subtask, raw robot observation -> binary mask (H, W) per camera.
MaskSource = Callable[[SubtaskSpec, Mapping[str, Any]], Mapping[str, NDArray[np.float32]]]


def sim_target_masks(robot: Any) -> MaskSource:
    """Masks from a :class:`examples.sim_robot.SimRobot`'s segmentation of the target."""
    def masks(subtask: SubtaskSpec, obs: Mapping[str, Any]) -> dict[str, NDArray[np.float32]]:
        if subtask.target not in INSTANCE_IDS:
            raise choice_error("target", subtask.target, tuple(INSTANCE_IDS))
        tid = INSTANCE_IDS[subtask.target]
        return {c: (robot.instances(c) == tid).astype(np.float32) for c in robot.cameras}

    return masks


class RobotEnv:
    """``observe`` / ``target_masks`` / ``step`` over a connected lerobot robot.

    Args:
        robot: A connected :class:`lerobot.robots.Robot` whose action features are its
            motors' absolute targets (``<motor>.pos``), arm joints then the gripper.
        space: The policy's action space.
        masks: Where target masks come from.
        kinematics: The arm's kinematics, for EE-delta actions (joint units: rad;
            ``joint_unit`` converts).
        joint_unit: Radians per arm-joint unit of the robot (SO-101 degrees: pi / 180).
        gripper: The gripper's (open, closed) values in the robot's units.
    """

    def __init__(self, robot: Any, space: ActionSpace, masks: MaskSource, *,
                 kinematics: RobotModel | None = None, joint_unit: float = 1.0,
                 gripper: tuple[float, float] = (0.08, 0.0)) -> None:  # fmt: skip
        self.robot, self.space, self.masks = robot, space, masks
        self.motors = tuple(robot.action_features)
        self.cameras = tuple(k for k, v in robot.observation_features.items()
                             if isinstance(v, tuple))  # fmt: skip
        if space.kind == "ee_delta" and kinematics is None:
            raise ConfigError("EE-delta actions need the arm's kinematics (a RobotModel)")
        self.kinematics, self.joint_unit, self.gripper = kinematics, joint_unit, gripper
        self.raw: dict[str, Any] = {}
        self.steps, self._observed_at = 0, -1
        self.sent: dict[str, float] = {}
        self._pos: NDArray[np.float64] | None = None
        self._rot: Rotation | None = None

    def reset(self) -> None:
        """Forget the commanded pose (after the robot was moved by someone else)."""
        self._pos, self._rot, self.raw = None, None, {}

    def observe(self) -> dict[str, Any]:
        """The dataset's observation: images per camera and ``observation.state``."""
        self.raw = dict(self.robot.get_observation())
        self._observed_at = self.steps
        obs: dict[str, Any] = {IMAGE_PREFIX + c: self.raw[c] for c in self.cameras}
        obs["observation.state"] = np.array([self.raw[m] for m in self.motors], np.float32)
        return obs

    @property
    def stale(self) -> bool:
        """Whether an action was sent since the last observation (or none was made)."""
        return self._observed_at != self.steps

    def target_masks(self, subtask: SubtaskSpec) -> Mapping[str, NDArray[np.float32]]:
        """Mask (H, W) per camera of ``subtask``'s target in the last observation."""
        if not self.raw:
            self.observe()
        return self.masks(subtask, self.raw)

    def step(self, action: NDArray[np.float64]) -> None:
        """Send one policy action (A,); the targets sent are :attr:`sent`."""
        a = np.asarray(action, dtype=float)
        if self.space.kind == "joint_absolute":
            if a.shape != (len(self.motors),):
                raise ConfigError(f"a joint action has {len(self.motors)} values "
                                  f"({list(self.motors)}), got shape {a.shape}")  # fmt: skip
            targets = a
        else:
            targets = self._ee_targets(a)
        self.steps += 1
        self.sent = self.robot.send_action(dict(zip(self.motors, map(float, targets),
                                                    strict=True)))  # fmt: skip

    def _measured_q(self) -> NDArray[np.float64]:
        """Arm joints (rad) of an observation made after the last action (one is made if
        none was: the runner's Progress-Head readings observe after every action)."""
        if self.stale:
            self.observe()
        return np.array([self.raw[m] for m in self.motors[:-1]], float) * self.joint_unit

    def _ee_targets(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """EE delta (7,) -> joint targets (robot units) + gripper value."""
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise ConfigError(f"an EE-delta action is 7 finite numbers, got {a!r}")
        kin = self.kinematics
        if kin is None:
            raise ConfigError("EE-delta actions need the arm's kinematics (a RobotModel)")
        q = self._measured_q()
        m_pos, m_quat = kin.fk(q)
        m_rot = Rotation.from_quat(m_quat)
        self._pos, self._rot = next_command(
            m_pos if self._pos is None else self._pos, m_rot if self._rot is None else self._rot,
            m_pos, m_rot, a, self.space)
        ik = solve_ik(kin, self._pos, self._rot.as_quat(), q, config=EE_IK, q_posture=HOME_Q)
        lo, hi = self.space.gripper_open, self.space.gripper_closed
        t = float(np.clip((a[6] - lo) / (hi - lo), 0.0, 1.0))
        grip = self.gripper[0] + t * (self.gripper[1] - self.gripper[0])
        return np.append(ik.q / self.joint_unit, grip)
