"""One arm as a dataset records it: URDF, EE frame, joints, and the dataset's units and names.

A :class:`RobotSpec` says everything the toolkit needs to read a dataset's joints: the
URDF (kinematics), the EE frame, the arm joints (URDF names, in the URDF's chain order), the
dataset's component name for each of them (lerobot's ``names`` in ``info.json``, e.g.
``shoulder_pan.pos``), the arm joints' units in the dataset, and the gripper (URDF joint,
component name, open/closed values in the dataset's own units). :meth:`RobotSpec.to_dict`
is the ``robot`` entry of ``meta/rain/info.json``; :func:`rrs.core.robot_file.spec_from_dict`
reads it back.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError, choice_error
from rrs.core.lerobot_calibration import normalized_to_rad, rad_to_normalized
from rrs.core.urdf_paths import resolve_urdf

__all__ = ["JOINT_UNITS", "RobotSpec"]

#: Units of the arm joints in a dataset. ``range_m100_100`` is lerobot's normalised range
#: (``MotorNormMode.RANGE_M100_100``); only the robot's calibration file maps it to angles.
JOINT_UNITS = ("rad", "deg", "range_m100_100")
_DEFAULT_ACCELERATION = 10.0  # rad/s^2 when neither the URDF nor the spec give one


@dataclass(frozen=True)
class RobotSpec:
    """One arm, as a dataset records it.

    Attributes:
        name: Short name (``panda``, ``so101`` or the user's).
        urdf: URDF path, or ``example-robot-data:<path>``.
        ee_frame: EE frame of the URDF (link or fixed-joint frame).
        arm_joints: URDF names of the arm joints, in the URDF's chain order (= ``q`` order
            of :class:`rrs.core.robot.RobotModel`). Every other URDF joint is locked.
        joint_features: The dataset's component name per arm joint (same order), as
            lerobot's ``names`` of ``observation.state`` / ``action`` list them.
        joint_units: Units of the arm joints in the dataset: one of :data:`JOINT_UNITS`.
        gripper_joint: URDF joint of the gripper ("" if none).
        gripper_feature: The dataset's component name of the gripper ("" if none).
        gripper_open: Gripper value (dataset units) when fully open.
        gripper_closed: Gripper value (dataset units) when fully closed.
        gripper_units: What the gripper values are (``m`` finger width, ``percent``, ...).
        base_frame: Name of the base frame the poses are in ("" = the URDF root).
        acceleration: Joint acceleration limits, rad/s^2, per arm joint (() = 10 each).
        calibration: lerobot calibration JSON, needed when ``joint_units`` is
            ``range_m100_100`` ("" otherwise).
    """

    name: str
    urdf: str
    ee_frame: str
    arm_joints: tuple[str, ...]
    joint_features: tuple[str, ...]
    joint_units: str = "rad"
    gripper_joint: str = ""
    gripper_feature: str = ""
    gripper_open: float = 1.0
    gripper_closed: float = 0.0
    gripper_units: str = ""
    base_frame: str = ""
    acceleration: tuple[float, ...] = ()
    calibration: str = ""

    def __post_init__(self) -> None:
        if self.joint_units not in JOINT_UNITS:
            raise choice_error(f"robot {self.name!r} joint_units", self.joint_units, JOINT_UNITS)
        if not self.arm_joints:
            raise ConfigError(f"robot {self.name!r}: arm_joints is empty")
        if len(self.joint_features) != len(self.arm_joints):
            raise ConfigError(
                f"robot {self.name!r}: {len(self.arm_joints)} arm joints {list(self.arm_joints)} "
                f"but {len(self.joint_features)} joint features {list(self.joint_features)}"
            )
        if self.acceleration and len(self.acceleration) != len(self.arm_joints):
            raise ConfigError(
                f"robot {self.name!r}: acceleration has {len(self.acceleration)} values, "
                f"expected one per arm joint ({len(self.arm_joints)})"
            )
        if self.gripper_open == self.gripper_closed:
            raise ConfigError(
                f"robot {self.name!r}: gripper_open and gripper_closed are both "
                f"{self.gripper_open}; they must differ"
            )
        if self.joint_units == "range_m100_100" and not self.calibration:
            raise ConfigError(
                f"robot {self.name!r}: arm joints in lerobot's normalised -100..100 range need "
                "the robot's calibration file: pass --calibration CALIBRATION.json (lerobot "
                "writes it under ~/.cache/huggingface/lerobot/calibration/robots/<robot>/<id>.json)"
                ", or record with use_degrees=True"
            )

    @property
    def n_arm(self) -> int:
        """Number of arm joints."""
        return len(self.arm_joints)

    def urdf_path(self) -> Path:
        """The URDF file (``example-robot-data:`` references resolved)."""
        return resolve_urdf(self.urdf)

    def acceleration_limits(self) -> NDArray[np.float64]:
        """Acceleration limits (n_arm,), rad/s^2."""
        if self.acceleration:
            return np.asarray(self.acceleration, dtype=np.float64)
        return np.full(self.n_arm, _DEFAULT_ACCELERATION)

    def arm_to_rad(self, values: NDArray[Any]) -> NDArray[np.float64]:
        """Arm joint values in the dataset's units (..., n_arm) -> URDF radians (..., n_arm)."""
        v = np.asarray(values, dtype=np.float64)
        if self.joint_units == "deg":
            return np.deg2rad(v)
        if self.joint_units == "range_m100_100":
            return normalized_to_rad(v, self.calibration, self.arm_joints)
        return v.copy()

    def arm_from_rad(self, q: NDArray[Any]) -> NDArray[np.float64]:
        """URDF radians (..., n_arm) -> the dataset's units (inverse of :meth:`arm_to_rad`)."""
        v = np.asarray(q, dtype=np.float64)
        if self.joint_units == "deg":
            return np.rad2deg(v)
        if self.joint_units == "range_m100_100":
            return rad_to_normalized(v, self.calibration, self.arm_joints)
        return v.copy()

    def gripper_fraction(self, values: NDArray[Any]) -> NDArray[np.float64]:
        """How closed the gripper is: 0 at ``gripper_open``, 1 at ``gripper_closed`` (unclipped)."""
        g = np.asarray(values, dtype=np.float64)
        return (g - self.gripper_open) / (self.gripper_closed - self.gripper_open)

    def to_dict(self) -> dict[str, Any]:
        """The ``robot`` entry of ``meta/rain/info.json`` (JSON-ready)."""
        d = dataclasses.asdict(self)
        for key in ("arm_joints", "joint_features", "acceleration"):
            d[key] = list(d[key])
        return d
