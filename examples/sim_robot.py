"""The embedded MuJoCo scene as a lerobot robot (:class:`lerobot.robots.Robot`).

:class:`SimRobot` is what the dashboard's Act page and ``rrs run`` drive: the same
``observation_features`` / ``action_features`` / ``connect`` / ``get_observation`` /
``send_action`` / ``disconnect`` as lerobot's ``SOFollower``, so a real arm that lerobot
drives can replace it (docs/lerobot-robot.md). Feature names are the arm's dataset names
(:mod:`rrs.core.robots`) with lerobot's ``.pos`` suffix: ``shoulder_pan.pos`` ..
``gripper.pos`` for the SO-101 (degrees, gripper 0 closed .. 100 open, as lerobot's
follower), ``panda_joint1.pos`` .. ``panda_joint7.pos`` (rad) and ``gripper_width.pos`` (m)
for the Panda; one ``(H, W, 3)`` uint8 image per camera under its bare name.

:meth:`SimRobot.send_action` takes absolute joint targets and runs one frame of physics
(``sim.substeps`` steps), the targets interpolated from the last ones with a constant
velocity feed-forward, as :class:`examples.joint_controller.JointPositionController` does.
What a real robot does not have is outside the interface and named so: :meth:`reset`
(place a layout), :meth:`instances` (the simulator's segmentation of the last observation).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from lerobot.robots import Robot, RobotConfig
from numpy.typing import NDArray

from examples.demo_rig import get_rig
from examples.tasks import Layout
from rrs.core.errors import ConfigError, RainError


def _pos(name: str) -> str:
    return name if name.endswith(".pos") else f"{name}.pos"


@dataclass(kw_only=True)
class SimRobotConfig(RobotConfig):
    """Which embedded scene, and at what image size.

    Attributes:
        robot: ``panda`` or ``so101``.
        resolution: Square image size of every camera, pixels.
    """

    robot: str = "panda"
    resolution: int = 64

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 16 <= self.resolution <= 640:
            raise ConfigError(f"resolution={self.resolution}: must be in 16..640 pixels")
        given: Path | None = getattr(self, "calibration_dir", None)
        if given is None:  # a simulator needs no calibration file
            self.calibration_dir = Path(tempfile.gettempdir()) / "rrs-sim-calibration"


class SimRobot(Robot):
    """The Panda or SO-101 tabletop behind lerobot's robot interface."""

    config_class = SimRobotConfig
    name = "rrs_sim"

    def __init__(self, config: SimRobotConfig) -> None:
        super().__init__(config)
        self.config = config
        self.rig = get_rig(config.robot)  # raises listing the robots
        self.motors = tuple(_pos(n) for n in self.rig.joint_names)
        self.cameras = tuple(self.rig.cameras)
        self.sim: Any = None
        self._target: NDArray[np.float64] | None = None
        self._instances: dict[str, NDArray[np.uint8]] = {}
        # Dataset units -> simulator units of the arm joints (SO-101: degrees).
        self._unit = np.pi / 180 if self.rig.robot.joint_units == "deg" else 1.0

    @property
    def observation_features(self) -> dict[str, Any]:
        """``<motor>.pos`` -> float per joint and gripper; camera -> (H, W, 3)."""
        size = self.config.resolution
        return {**{m: float for m in self.motors}, **{c: (size, size, 3) for c in self.cameras}}

    @property
    def action_features(self) -> dict[str, type]:
        """``<motor>.pos`` -> float: absolute targets in the observation's units."""
        return {m: float for m in self.motors}

    @property
    def is_connected(self) -> bool:
        return self.sim is not None

    @property
    def is_calibrated(self) -> bool:
        return True

    def connect(self, calibrate: bool = True) -> None:
        """Build the scene (a first layout: the rig's sample for seed 0)."""
        if self.sim is None:
            self.sim = self.rig.new_sim()
            self.reset(self.rig.sample_layout(np.random.default_rng(0)))

    def calibrate(self) -> None:
        """Nothing to calibrate in a simulator."""

    def configure(self) -> None:
        """Nothing to configure in a simulator."""

    def _need(self) -> Any:
        if self.sim is None:
            raise RainError("the simulated robot is not connected: call connect() first")
        return self.sim

    def reset(self, layout: Layout) -> None:
        """Simulator only: place ``layout``, the arm at home, the gripper open."""
        sim = self._need()
        sim.reset(layout)
        self._target = None
        self._instances = {}

    def get_observation(self) -> dict[str, Any]:
        """Joint and gripper positions (dataset units) and one RGB image per camera."""
        sim = self._need()
        state = sim.robot_state().astype(float)
        obs: dict[str, Any] = {m: float(v) for m, v in zip(self.motors, state, strict=True)}
        for cam in self.cameras:
            frame = sim.render(cam, self.config.resolution)
            obs[cam] = frame.rgb
            self._instances[cam] = frame.instances
        return obs

    def instances(self, camera: str) -> NDArray[np.uint8]:
        """Simulator only: instance ids (H, W) of ``camera`` in the last observation."""
        if camera not in self._instances:
            raise RainError(f"no observation of camera {camera!r} yet: get_observation() first")
        return self._instances[camera]

    def send_action(self, action: dict[str, Any]) -> dict[str, Any]:
        """Absolute targets ``<motor>.pos`` (dataset units) for one frame of physics."""
        sim = self._need()
        missing = [m for m in self.motors if m not in action]
        if missing:
            raise ConfigError(f"action lacks {missing}; the robot's action features are "
                              f"{list(self.motors)}")  # fmt: skip
        values = np.array([float(action[m]) for m in self.motors])
        if not np.all(np.isfinite(values)):
            raise ConfigError(f"action has non-finite values: {values.tolist()} for {self.motors}")
        target = values[:-1] * self._unit
        grip = self._gripper_command(float(values[-1]))
        q0 = sim.arm_q if self._target is None else self._target
        n, qd = sim.substeps, (target - q0) * sim.fps
        for i in range(1, n + 1):
            sim.command(q0 + (target - q0) * (i / n), qd, grip)
            sim.step()
        sim.forward()
        self._target = target
        return {m: float(v) for m, v in zip(self.motors, values, strict=True)}

    def _gripper_command(self, value: float) -> float:
        """Gripper value (dataset units) -> the simulator's -1 (open) .. +1 (closed)."""
        lo, hi = self.rig.robot.gripper_open, self.rig.robot.gripper_closed
        return float(np.clip(2.0 * (value - lo) / (hi - lo) - 1.0, -1.0, 1.0))

    def tcp_position(self) -> NDArray[np.float64]:
        """Simulator only: the TCP position (3,), m, base frame."""
        return np.asarray(self._need().ee_pose()[0], float)

    def disconnect(self) -> None:
        """Free the renderers."""
        if self.sim is not None:
            self.sim.close()
            self.sim = None
