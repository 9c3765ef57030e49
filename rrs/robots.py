"""Robot descriptions: which URDF, which frame and joints, and the dataset's units and names.

A :class:`RobotSpec` says everything the toolkit needs to read a dataset's joints: the
URDF (kinematics), the EE frame, the arm joints (URDF names, in the URDF's chain order), the
dataset's component name for each of them (lerobot's ``names`` in ``info.json``, e.g.
``shoulder_pan.pos``), the arm joints' units in the dataset, and the gripper (URDF joint,
component name, open/closed values in the dataset's own units).

Presets: ``panda`` (the embedded MuJoCo default: radians, finger width in m) and ``so101``
(a ``lerobot-record`` SO-101 follower with ``use_degrees``: degrees, URDF rad = deg2rad,
gripper 0 closed .. 100 open). :func:`resolve_robot` takes a preset name, a URDF path or a
robot file (JSON/YAML with the fields below); :meth:`RobotSpec.to_dict` is the ``robot``
entry of ``meta/rain/info.json`` and :meth:`RobotSpec.from_dict` reads it back.

A URDF written ``example-robot-data:<path>`` is ``<path>`` under the installed
``example-robot-data`` package's ``robots/`` folder (portable across machines).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.errors import ConfigError, choice_error
from rrs.urdf_paths import ERD_PREFIX, example_robot_data_dir, resolve_urdf

__all__ = ["ERD_PREFIX", "JOINT_UNITS", "PRESETS", "ROBOT_ALIASES", "ROBOT_PRESETS", "RobotSpec",
           "example_robot_data_dir", "resolve_robot", "resolve_urdf"]  # fmt: skip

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
            of :class:`rrs.robot.RobotModel`). Every other URDF joint is locked.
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
            from rrs.lerobot_calibration import normalized_to_rad

            return normalized_to_rad(v, self)
        return v.copy()

    def arm_from_rad(self, q: NDArray[Any]) -> NDArray[np.float64]:
        """URDF radians (..., n_arm) -> the dataset's units (inverse of :meth:`arm_to_rad`)."""
        v = np.asarray(q, dtype=np.float64)
        if self.joint_units == "deg":
            return np.rad2deg(v)
        if self.joint_units == "range_m100_100":
            from rrs.lerobot_calibration import rad_to_normalized

            return rad_to_normalized(v, self)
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

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RobotSpec:
        """Read a ``robot`` entry (or a robot file's contents).

        An entry naming a preset (``panda``, ``franka_panda``, ``so101``) starts from the
        preset, so older entries with only ``name``/``urdf``/``ee_frame``/``arm_joints`` read.

        Raises:
            ConfigError: Unknown keys or missing required fields, named.
        """
        fields = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - fields - _IGNORED_KEYS)
        if unknown:
            raise ConfigError(f"robot entry has unknown keys {unknown}; known: {sorted(fields)}")
        given = {k: v for k, v in d.items() if k in fields}
        for key in ("arm_joints", "joint_features", "acceleration"):
            if key in given:
                given[key] = tuple(given[key])
        base = PRESETS.get(ROBOT_ALIASES.get(str(d.get("name", "")), str(d.get("name", ""))))
        from rrs.robot_file import in_chain_order

        if base is not None:
            given.pop("name", None)
            return in_chain_order(_override(base, given))
        missing = [k for k in ("name", "urdf", "ee_frame", "arm_joints") if k not in given]
        if missing:
            raise ConfigError(f"robot entry lacks {missing} (has {sorted(d)})")
        given.setdefault("joint_features", given["arm_joints"])
        try:
            return in_chain_order(cls(**given))
        except TypeError as exc:
            raise ConfigError(f"robot entry {d}: {exc}") from exc


#: Keys older ``robot`` entries carry that the spec does not model.
_IGNORED_KEYS = frozenset({"state_gripper", "ee_pose_feature", "ee_pose_frame"})

_PANDA_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
_SO101_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll")

PRESETS: dict[str, RobotSpec] = {
    "panda": RobotSpec(
        name="panda",
        urdf=ERD_PREFIX + "panda_description/urdf/panda.urdf",
        ee_frame="panda_hand_tcp",
        arm_joints=_PANDA_JOINTS,
        joint_features=_PANDA_JOINTS,
        joint_units="rad",
        gripper_joint="panda_finger_joint1",
        gripper_feature="gripper_width",
        gripper_open=0.08,
        gripper_closed=0.0,
        gripper_units="m (finger width = 2 x panda_finger_joint1)",
        base_frame="panda_link0",
        acceleration=(15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    ),
    "so101": RobotSpec(
        name="so101",
        urdf=ERD_PREFIX + "so_arm_description/urdf/so101.urdf",
        ee_frame="gripper_frame_link",
        arm_joints=_SO101_JOINTS,
        joint_features=tuple(f"{j}.pos" for j in _SO101_JOINTS),
        joint_units="deg",
        gripper_joint="gripper",
        gripper_feature="gripper.pos",
        gripper_open=100.0,
        gripper_closed=0.0,
        gripper_units="percent (lerobot RANGE_0_100)",
        base_frame="base_link",
    ),
}
ROBOT_PRESETS = PRESETS  # the name rrs exports
ROBOT_ALIASES = {"franka_panda": "panda", "so101_follower": "so101", "so_101": "so101"}


def _override(base: RobotSpec, given: dict[str, Any]) -> RobotSpec:
    """``base`` with ``given`` fields; arm joints given alone keep their features (the
    joint names) and the preset's per-joint accelerations, by name."""
    given = dict(given)
    if "arm_joints" in given:
        joints = tuple(given["arm_joints"])
        given.setdefault("joint_features", joints)
        by_name = dict(zip(base.arm_joints, base.acceleration, strict=False))
        if "acceleration" not in given:
            known = all(j in by_name for j in joints)
            given["acceleration"] = tuple(by_name[j] for j in joints) if known else ()
    return dataclasses.replace(base, **given)


def resolve_robot(name_or_urdf: str, **overrides: Any) -> RobotSpec:
    """The robot a ``--robot`` value names, with field overrides applied.

    Args:
        name_or_urdf: A preset name (see :data:`PRESETS`), a URDF path (then ``ee_frame``
            must be given; ``arm_joints`` default to the URDF's movable joints but the
            gripper), or a robot file (``.json`` / ``.yaml`` with :class:`RobotSpec` fields).
        **overrides: :class:`RobotSpec` fields (``None`` values are ignored). Arm joints
            given for a URDF are put in its chain order (their features follow them).

    Raises:
        ConfigError: Unknown name (the message lists the presets), unknown override, a
            joint or frame the URDF does not have.
    """
    from rrs.robot_file import in_chain_order, load_robot_file, spec_from_urdf

    fields = {f.name for f in dataclasses.fields(RobotSpec)}
    bad = sorted(set(overrides) - fields)
    if bad:
        raise ConfigError(f"unknown robot option(s) {bad}; known: {sorted(fields)}")
    given = {k: v for k, v in overrides.items() if v is not None}
    key = ROBOT_ALIASES.get(name_or_urdf, name_or_urdf)
    if key in PRESETS:
        return in_chain_order(_override(PRESETS[key], given))
    path = Path(name_or_urdf).expanduser()
    suffix = path.suffix.lower()
    if suffix in (".json", ".yaml", ".yml") and path.is_file():
        return load_robot_file(path, **given)
    if suffix == ".urdf" or name_or_urdf.startswith(ERD_PREFIX):
        return spec_from_urdf(name_or_urdf, **given)
    raise ConfigError(
        f"--robot {name_or_urdf!r} is neither a preset ({', '.join(sorted(PRESETS))}), "
        "a URDF file (.urdf, with --ee-frame) nor a robot file (.json/.yaml)"
    )
