"""Robot kinematics from a URDF through pinocchio: any arm a :class:`rrs.core.robots.RobotSpec`
describes (:meth:`RobotModel.from_spec`), the Franka Panda by default.

The Panda URDF is the one shipped by the ``example-robot-data`` package; it is the
toolkit's single kinematics source (``pin.buildModelFromMJCF`` drops frames), and the
MuJoCo scene loads the same file (:func:`panda_urdf_path`). The arm API works on the
7 arm joints; the finger joints are locked (at their lower limit) in a reduced model.

The end-effector frame is ``panda_hand_tcp``: the tool centre point between the
fingertips, 0.1034 m along the hand's z axis from ``panda_hand``.

Poses are in the robot base frame (``panda_link0``); quaternions are (x, y, z, w) as
scipy's ``Rotation.as_quat()`` (pinocchio's own order differs, see :meth:`RobotModel.fk`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core._jit import HAVE_NUMBA
from rrs.core._optional import require
from rrs.core.chain import Chain
from rrs.core.errors import ConfigError
from rrs.core.robots import PRESETS, RobotSpec, example_robot_data_dir

PANDA_EE_FRAME = "panda_hand_tcp"
PANDA_FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
#: Franka's documented joint acceleration limits (rad/s^2); the URDF carries none.
PANDA_ACCELERATION_LIMITS = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
#: A comfortable in-limit home configuration (rad).
PANDA_HOME = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)


def panda_urdf_path() -> Path:
    """Path of the Panda URDF installed with ``example-robot-data``.

    Returns:
        Absolute path of ``panda_description/urdf/panda.urdf``. Its ``package://
        example-robot-data/...`` mesh URIs resolve against :func:`panda_package_dir`.
    """
    return PRESETS["panda"].urdf_path()


def panda_package_dir() -> Path:
    """Directory that ``package://`` URIs of the example-robot-data URDFs are relative to.

    Returns:
        The ``share`` directory holding ``example-robot-data/``: the URI
        ``package://example-robot-data/x`` is ``panda_package_dir() / "example-robot-data/x"``.
    """
    return example_robot_data_dir().parent


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits of the arm.

    Attributes:
        lower: Lower position limits, shape (n,), rad (m for prismatic joints).
        upper: Upper position limits, shape (n,).
        velocity: Velocity limits, shape (n,), rad/s.
        acceleration: Acceleration limits, shape (n,), rad/s^2.
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]


class RobotModel:
    """A fixed-base arm's kinematics: forward kinematics and frame Jacobian of its EE.

    Holds a pinocchio model and its data buffer; one instance is not thread-safe.
    """

    def __init__(self, model: Any, ee_frame: str, acceleration: NDArray[np.float64]) -> None:
        pin = require("pinocchio")
        if not model.existFrame(ee_frame):
            names = [f.name for f in model.frames]
            raise ConfigError(f"ee_frame={ee_frame!r} is not a frame of the model; frames: {names}")
        self._pin = pin
        self.model = model
        self.data = model.createData()
        self.ee_frame = ee_frame
        self.ee_frame_id = int(model.getFrameId(ee_frame))
        self.joint_names = tuple(model.names[i] for i in range(1, model.njoints))
        self.limits = JointLimits(
            lower=np.array(model.lowerPositionLimit, dtype=float),
            upper=np.array(model.upperPositionLimit, dtype=float),
            velocity=np.array(model.velocityLimit, dtype=float),
            acceleration=np.broadcast_to(np.asarray(acceleration, float), (model.nq,)).copy(),
        )
        #: The arm as arrays for the compiled IK; None where it is not a serial chain, or
        #: without numba (pinocchio's kinematics are faster than the kernels as Python).
        self.chain = Chain.from_model(model, self.ee_frame_id) if HAVE_NUMBA else None

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        *,
        ee_frame: str,
        locked_joints: tuple[str, ...] = (),
        acceleration: float | tuple[float, ...] = 10.0,
    ) -> RobotModel:
        """Build the model of a URDF, locking some joints (e.g. the fingers).

        Args:
            path: URDF file; meshes are not loaded (kinematics only).
            ee_frame: Name of the end-effector frame (a link or fixed-joint frame).
            locked_joints: Joints fixed at their lower limit and removed from ``q``.
            acceleration: Joint acceleration limit(s), rad/s^2 (URDFs carry none).
        """
        pin = require("pinocchio")
        full = pin.buildModelFromUrdf(str(path))
        ids = []
        for name in locked_joints:
            if not full.existJointName(name):
                raise ConfigError(f"locked joint {name!r} is not in {path}")
            ids.append(full.getJointId(name))
        q_lock = np.array(full.lowerPositionLimit, dtype=float)
        model = pin.buildReducedModel(full, ids, q_lock) if ids else full
        return cls(model, ee_frame, np.asarray(acceleration, dtype=float))

    @classmethod
    def from_spec(cls, spec: RobotSpec) -> RobotModel:
        """The arm a :class:`rrs.core.robots.RobotSpec` describes: its arm joints free, every
        other URDF joint (gripper, fingers) locked at its lower limit.

        ``q`` is in URDF radians, ordered as ``spec.arm_joints`` (the URDF's chain order).

        Raises:
            ConfigError: An arm joint the URDF lacks, or arm joints out of chain order
                (both sides listed).
        """
        pin = require("pinocchio")
        path = spec.urdf_path()
        full = pin.buildModelFromUrdf(str(path))
        names = [full.names[i] for i in range(1, full.njoints)]
        unknown = [j for j in spec.arm_joints if j not in names]
        if unknown:
            raise ConfigError(
                f"robot {spec.name!r}: joints {unknown} are not in {path}; its joints: {names}"
            )
        locked = tuple(n for n in names if n not in spec.arm_joints)
        robot = cls.from_urdf(
            path, ee_frame=spec.ee_frame, locked_joints=locked,
            acceleration=tuple(spec.acceleration_limits()),
        )  # fmt: skip
        if robot.joint_names != tuple(spec.arm_joints):
            raise ConfigError(
                f"robot {spec.name!r}: arm_joints {list(spec.arm_joints)} are not in the URDF's "
                f"chain order {list(robot.joint_names)}"
            )
        return robot

    @classmethod
    def panda(cls) -> RobotModel:
        """The Franka Panda arm (7 joints) with the ``panda_hand_tcp`` EE frame."""
        return cls.from_spec(PRESETS["panda"])

    @property
    def nq(self) -> int:
        """Number of (arm) joints."""
        return int(self.model.nq)

    def _check_q(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ConfigError(f"q must have shape ({self.nq},), got {q.shape}")
        return q

    def fk_se3(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """EE position (3,) in m and rotation matrix (3, 3) in the base frame."""
        pin = self._pin
        pin.framesForwardKinematics(self.model, self.data, self._check_q(q))
        oMf = self.data.oMf[self.ee_frame_id]
        return np.array(oMf.translation), np.array(oMf.rotation)

    def fk(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Forward kinematics of the EE frame.

        Args:
            q: Joint configuration, shape (nq,), rad.

        Returns:
            ``(position, quat)``: position (3,) in m and quaternion (4,) as (x, y, z, w),
            both in the base frame.
        """
        pos, rot = self.fk_se3(q)
        return pos, Rotation.from_matrix(rot).as_quat()

    def jacobian(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """EE frame Jacobian, shape (6, nq): rows (v, omega) in the base frame's axes.

        The linear rows are the velocity of the EE frame origin (m/s per rad/s); the
        angular rows the angular velocity (rad/s per rad/s), both in base-frame axes
        (pinocchio's ``LOCAL_WORLD_ALIGNED``). Also refreshes the EE placement.
        """
        pin = self._pin
        return np.array(
            pin.computeFrameJacobian(
                self.model, self.data, self._check_q(q), self.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
            )
        )

    def ee_placement(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position (3,) and rotation (3, 3) of the EE from the last fk/jacobian call."""
        oMf = self.data.oMf[self.ee_frame_id]
        return np.array(oMf.translation), np.array(oMf.rotation)

    def within_limits(self, q: NDArray[np.float64], *, tol: float = 1e-9) -> bool:
        """Whether ``q`` (nq,) lies inside the position limits (up to ``tol``)."""
        q = self._check_q(q)
        return bool(np.all(q >= self.limits.lower - tol) and np.all(q <= self.limits.upper + tol))
