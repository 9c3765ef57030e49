"""The scene's EE-delta controller: executes dataset actions (LIBERO convention) in MuJoCo.

It keeps a *commanded* TCP pose, initialised from the measured pose when it is reset,
and integrates each action into it (``p += a[:3] * pos_scale``,
``R = exp(a[3:6] * rot_scale) R``), exactly how :mod:`examples.demonstrator` recorded the
actions. Damped least-squares IK (pinocchio, warm-started) turns the commanded pose into
joint targets, which are interpolated over the frame's physics steps with a constant
velocity feed-forward. Replaying a demonstration's actions from its first frame therefore
repeats the demonstration; replaying a retarget label set executes the synthesised motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from examples.sim import TabletopSim
from rrs.errors import ConfigError
from rrs.ik import IKConfig, solve_ik
from rrs.robot import RobotModel

_IK = IKConfig(max_iterations=50, position_tolerance=2e-4, rotation_tolerance=2e-3)


@dataclass(frozen=True)
class StepReport:
    """What one controller step did.

    Attributes:
        ik_converged: Whether IK met its tolerances for the commanded pose.
        position_error: IK residual, m (the commanded pose may be out of reach).
        tracking_error: Distance between commanded and measured TCP after the step, m.
    """

    ik_converged: bool
    position_error: float
    tracking_error: float


class EEDeltaController:
    """Executes EE-delta actions in a :class:`TabletopSim`.

    Args:
        sim: The simulator; its state is whatever the caller restored.
        robot: Arm kinematics (default: the Panda from example-robot-data).
        space: The action convention of the dataset.
    """

    def __init__(self, sim: TabletopSim, robot: RobotModel | None = None,
                 space: ActionSpace | None = None) -> None:  # fmt: skip
        self.sim = sim
        self.robot = robot or RobotModel.panda()
        self.space = space or ActionSpace()
        if self.space.kind != "ee_delta":
            raise ConfigError(f"EEDeltaController needs an ee_delta action space, got "
                              f"{self.space.kind!r}")  # fmt: skip
        self.reset()

    def reset(self) -> None:
        """Start commanding from the simulator's current (measured) joint state."""
        self._q = self.sim.arm_q
        pos, quat = self.robot.fk(self._q)
        self._pos, self._rot = pos, Rotation.from_quat(quat)

    @property
    def commanded_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Commanded TCP position (3,) m and quaternion (x, y, z, w)."""
        return self._pos.copy(), np.asarray(self._rot.as_quat())

    def _gripper(self, value: float) -> float:
        """Dataset gripper value -> the simulator's -1 (open) .. +1 (closed) command."""
        lo, hi = self.space.gripper_open, self.space.gripper_closed
        return float(np.clip(2.0 * (value - lo) / (hi - lo) - 1.0, -1.0, 1.0))

    def step(self, action: NDArray[np.float64]) -> StepReport:
        """Apply one action (7,) for one dataset frame (``sim.substeps`` physics steps)."""
        a = np.asarray(action, dtype=float)
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise ConfigError(f"an EE-delta action is 7 finite numbers, got {a!r}")
        self._pos = self._pos + a[:3] * self.space.pos_scale
        self._rot = Rotation.from_rotvec(a[3:6] * self.space.rot_scale) * self._rot
        ik = solve_ik(self.robot, self._pos, self._rot.as_quat(), self._q, config=_IK)
        n = self.sim.substeps
        qd = (ik.q - self._q) * self.sim.fps
        grip = self._gripper(a[6])
        for i in range(1, n + 1):
            self.sim.command(self._q + (ik.q - self._q) * (i / n), qd, grip)
            self.sim.step()
        self._q = ik.q
        self.sim.forward()
        measured = self.sim.ee_pose()[0]
        return StepReport(ik.converged, ik.position_error,
                          float(np.linalg.norm(measured - self._pos)))  # fmt: skip

    def run(self, actions: NDArray[np.float64]) -> list[StepReport]:
        """Apply a sequence of actions (T, 7); returns one report per action."""
        return [self.step(a) for a in np.asarray(actions, dtype=float)]
