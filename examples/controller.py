"""The scene's EE-delta controller: executes dataset actions (LIBERO convention) in MuJoCo.

It keeps a *commanded* TCP pose, initialised from the measured pose when it is reset,
and integrates each action into it (``p += a[:3] * pos_scale``,
``R = exp(a[3:6] * rot_scale) R``), exactly how :mod:`examples.demonstrator` recorded the
actions. Before each action the commanded pose is pulled to within ``max_drift`` (2 cm) and
``max_rot_drift`` (0.2 rad) of the *measured* TCP pose, then the delta is added. LIBERO
applies each delta to the measured pose; without a bound a motion blocked by contact (the
table, a closed drawer) winds the commanded pose up, and later opposite actions are eaten by
the accumulated error (a policy once drove the commanded z 15 cm below the table while the
TCP sat on it). Free-space tracking error is ~2 mm and contact pushes ~1 cm, so the bound
leaves recorded replays unchanged. Damped least-squares IK (pinocchio, warm-started) turns
the commanded pose into joint targets, its nullspace pulled toward the same posture as the
demonstrator's planner (``scene.HOME_Q``): the Panda is redundant, and with the warm start as
the posture the replayed joints drifted up to 0.5 rad from the recorded ones while the TCP
followed, so a policy that reads the joint state saw states it was never trained on. The
joint targets are interpolated over the frame's physics steps with a constant velocity
feed-forward. Replaying a demonstration's actions from its
first frame therefore repeats the demonstration; replaying a retarget label set executes
the synthesised motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from examples import scene
from examples.sim import TabletopSim
from rrs.core.errors import ConfigError
from rrs.core.ik import IKConfig, solve_ik
from rrs.core.robot import RobotModel

#: The IK that turns a commanded TCP pose into joint targets.
EE_IK = IKConfig(max_iterations=50, position_tolerance=2e-4, rotation_tolerance=2e-3)
#: Largest distance between the commanded and the measured TCP position, m.
MAX_DRIFT = 0.02
#: Largest angle between the commanded and the measured TCP orientation, rad.
MAX_ROT_DRIFT = 0.2


def bound_drift(
    commanded: NDArray[np.float64], measured: NDArray[np.float64], limit: float
) -> NDArray[np.float64]:
    """``commanded`` moved onto the ball of radius ``limit`` around ``measured`` if outside.

    Works for positions (3,) in m and for rotation vectors (3,) in rad alike.
    """
    offset = np.asarray(commanded, float) - np.asarray(measured, float)
    norm = float(np.linalg.norm(offset))
    return measured + offset * (limit / norm) if norm > limit else np.asarray(commanded, float)


def next_command(pos: NDArray[np.float64], rot: Rotation, measured_pos: NDArray[np.float64],
                 measured_rot: Rotation, action: NDArray[np.float64], space: ActionSpace, *,
                 max_drift: float = MAX_DRIFT, max_rot_drift: float = MAX_ROT_DRIFT,
                 ) -> tuple[NDArray[np.float64], Rotation]:  # fmt: skip
    """The commanded TCP pose after one EE-delta action (7,): the commanded pose (m, and a
    rotation) pulled to within the drift bounds of the measured one, then moved by the action
    (``p += a[:3] * pos_scale``, ``R = exp(a[3:6] * rot_scale) R``)."""
    pos = bound_drift(pos, measured_pos, max_drift)
    err = (rot * measured_rot.inv()).as_rotvec()
    rot = Rotation.from_rotvec(bound_drift(err, np.zeros(3), max_rot_drift)) * measured_rot
    return pos + action[:3] * space.pos_scale, Rotation.from_rotvec(
        action[3:6] * space.rot_scale) * rot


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
        max_drift: Bound on |commanded - measured| TCP position, m (``inf``: no bound).
        max_rot_drift: Bound on the commanded-to-measured rotation angle, rad.
        posture: Nullspace posture of the IK, (nq,) rad (default ``scene.HOME_Q``, the
            demonstrator's).
    """

    def __init__(self, sim: TabletopSim, robot: RobotModel | None = None,
                 space: ActionSpace | None = None, *, max_drift: float = MAX_DRIFT,
                 max_rot_drift: float = MAX_ROT_DRIFT,
                 posture: NDArray[np.float64] | None = None) -> None:  # fmt: skip
        if not (max_drift > 0 and max_rot_drift > 0):
            raise ConfigError(f"max_drift={max_drift} m and max_rot_drift={max_rot_drift} rad "
                              "must be positive")  # fmt: skip
        self.max_drift, self.max_rot_drift = float(max_drift), float(max_rot_drift)
        self.sim = sim
        self.robot = robot or RobotModel.panda()
        self.posture = np.asarray(scene.HOME_Q if posture is None else posture, dtype=float)
        if self.posture.shape != (self.robot.nq,):
            raise ConfigError(f"posture has shape {self.posture.shape}; the robot has "
                              f"{self.robot.nq} joints")  # fmt: skip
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
        m_pos, m_quat = self.robot.fk(self.sim.arm_q)
        self._pos, self._rot = next_command(self._pos, self._rot, m_pos, Rotation.from_quat(m_quat),
                                            a, self.space, max_drift=self.max_drift,
                                            max_rot_drift=self.max_rot_drift)  # fmt: skip
        ik = solve_ik(self.robot, self._pos, self._rot.as_quat(), self._q, config=EE_IK,
                      q_posture=self.posture)  # fmt: skip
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
