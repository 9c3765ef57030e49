"""The scene's joint position controller: executes joint-absolute dataset actions in MuJoCo.

A joint-absolute action ``a_k = (q*_{k+1}, g_k)`` holds the arm's joint targets for the
next frame in the dataset's units (``unit`` radians per unit: 1 for radians, pi/180 for
degrees) and a gripper command in the dataset's gripper units (``space.gripper_open`` ..
``space.gripper_closed``). Over the frame's physics steps the targets are interpolated
linearly from the previous targets to ``q*_{k+1}`` with the matching constant velocity
feed-forward, the way :mod:`examples.demonstrator` drives the arm, so replaying a
demonstration's actions from its first frame repeats it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import ConfigError


@dataclass(frozen=True)
class JointStepReport:
    """What one controller step did.

    Attributes:
        joint_error: Largest |q* - q| over the arm joints after the step, rad.
        tracking_error: Distance between FK of the targets and the measured TCP, m (0.0
            without kinematics).
        ik_converged: Always True: joint targets need no IK.
    """

    joint_error: float
    tracking_error: float
    ik_converged: bool = True


def gripper_command(value: float, space: ActionSpace) -> float:
    """Dataset gripper value -> the simulator's -1 (open) .. +1 (closed) command."""
    lo, hi = space.gripper_open, space.gripper_closed
    return float(np.clip(2.0 * (value - lo) / (hi - lo) - 1.0, -1.0, 1.0))


class JointPositionController:
    """Executes joint-absolute actions (n arm joints + gripper) in a tabletop simulator.

    Args:
        sim: The simulator (:class:`examples.sim.TabletopSim`); its state is whatever the
            caller restored.
        space: The dataset's action space (``kind == "joint_absolute"``).
        unit: Radians per action unit of the arm joints (1.0 or ``np.pi / 180``).
        robot: Optional kinematics (:class:`rrs.core.robot.RobotModel`) to report TCP errors.
    """

    def __init__(self, sim: Any, space: ActionSpace, *, unit: float = 1.0,
                 robot: Any = None) -> None:  # fmt: skip
        if space.kind != "joint_absolute":
            raise ConfigError(f"JointPositionController needs a joint_absolute action space, "
                              f"got {space.kind!r}")  # fmt: skip
        if not unit > 0:
            raise ConfigError(f"unit={unit}: radians per action unit must be positive")
        self.sim, self.space, self.unit, self.robot = sim, space, float(unit), robot
        self.reset()

    def reset(self) -> None:
        """Start interpolating from the simulator's current joint targets: its
        ``arm_command`` (the servo targets a restored state holds, for arms whose follower
        lags its commands), else the measured joints."""
        measured = self.sim.arm_q
        cmd = getattr(self.sim, "arm_command", None)
        ok = cmd is not None and np.all(np.isfinite(cmd)) and np.abs(cmd - measured).max() < 0.3
        self._q = np.array(cmd, dtype=float) if ok else measured

    def step(self, action: NDArray[np.float64]) -> JointStepReport:
        """Apply one action (n + 1,) for one dataset frame (``sim.substeps`` physics steps)."""
        a = np.asarray(action, dtype=float)
        n_arm = len(self._q)
        if a.shape != (n_arm + 1,) or not np.all(np.isfinite(a)):
            raise ConfigError(f"a joint-absolute action is {n_arm + 1} finite numbers "
                              f"({n_arm} joints + gripper), got {a!r}")  # fmt: skip
        target = a[:n_arm] * self.unit
        grip = gripper_command(float(a[n_arm]), self.space)
        n, q0 = self.sim.substeps, self._q
        qd = (target - q0) * self.sim.fps
        for i in range(1, n + 1):
            self.sim.command(q0 + (target - q0) * (i / n), qd, grip)
            self.sim.step()
        self._q = target
        self.sim.forward()
        err = float(np.max(np.abs(self.sim.arm_q - target)))
        pos_err = 0.0
        if self.robot is not None:
            pos_err = float(np.linalg.norm(self.robot.fk(target)[0] - self.sim.ee_pose()[0]))
        return JointStepReport(err, pos_err)

    def lift(self, height: float, steps: int, *, gripper: float) -> list[JointStepReport]:
        """Raise the EE ``height`` (m) straight up in ``steps`` frames, orientation kept,
        gripper command ``gripper`` (dataset units); needs ``robot`` for the IK.

        Raises:
            ConfigError: No kinematics were given.
        """
        from rrs.core.ik import solve_ik

        if self.robot is None:
            raise ConfigError("JointPositionController.lift needs the robot's kinematics")
        q = self._q.copy()
        pos, quat = self.robot.fk(q)
        out = []
        for k in range(1, steps + 1):
            res = solve_ik(self.robot, pos + [0.0, 0.0, height * k / steps], quat, q)
            q = res.q
            out.append(self.step(np.append(q / self.unit, gripper)))
        return out

    def run(self, actions: NDArray[np.float64]) -> list[JointStepReport]:
        """Apply a sequence of actions (T, n + 1); returns one report per action."""
        return [self.step(a) for a in np.asarray(actions, dtype=float)]
