"""EE pose per frame: forward kinematics of the joint state, or the dataset's own EE state.

``label.ee_pose`` is (T, 7): position (m) and quaternion (x, y, z, w) of the EE frame in
the robot base frame. Two sources:

- ``"fk"``: pinocchio forward kinematics of the arm joints in ``observation.state``. The
  URDF, EE frame and joint names come from ``meta/rain`` ``robot`` (``urdf``, ``ee_frame``,
  ``arm_joints``) unless given. A URDF written ``example-robot-data:<path>`` is looked up in
  the installed example-robot-data package. Joints of the URDF that are not arm joints (the
  fingers) are locked.
- ``"state"``: the state records the EE pose LIBERO-style: position (3) then axis-angle (3)
  starting at ``state_offset``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs._optional import require
from rrs.errors import ConfigError, DatasetError, choice_error
from rrs.robot import RobotModel, panda_package_dir

EE_SOURCES = ("fk", "state")
_ERD = "example-robot-data:"


@dataclass(frozen=True)
class EESource:
    """Where the EE pose comes from.

    Attributes:
        kind: ``"fk"`` or ``"state"``.
        urdf: URDF path (``None``: ``meta/rain`` robot ``urdf``).
        ee_frame: EE frame of the URDF (``None``: ``meta/rain`` robot ``ee_frame``).
        joints: Names of the arm joints, in ``observation.state`` naming (``None``:
            ``meta/rain`` robot ``arm_joints``, else the URDF's movable joints in order).
        state_offset: For ``"state"``: index of the EE x in ``observation.state``.
    """

    kind: str = "fk"
    urdf: str | None = None
    ee_frame: str | None = None
    joints: tuple[str, ...] | None = None
    state_offset: int = 0

    def __post_init__(self) -> None:
        if self.kind not in EE_SOURCES:
            raise choice_error("ee_source", self.kind, EE_SOURCES)
        if self.state_offset < 0:
            raise ConfigError(f"state_offset={self.state_offset}: must be >= 0")


def resolve_urdf(spec: str) -> Path:
    """A URDF path, with ``example-robot-data:<path>`` resolved in that package."""
    if spec.startswith(_ERD):
        path = panda_package_dir() / "example-robot-data" / "robots" / spec[len(_ERD) :]
    else:
        path = Path(spec).expanduser()
    if not path.is_file():
        raise ConfigError(f"URDF {spec!r} not found (looked at {path})")
    return path


def robot_model(source: EESource, robot: dict[str, Any]) -> RobotModel:
    """The kinematic model for ``source`` with ``meta/rain`` ``robot`` as the fallback."""
    urdf = source.urdf or robot.get("urdf")
    ee_frame = source.ee_frame or robot.get("ee_frame")
    if not urdf or not ee_frame:
        raise ConfigError(
            "EE pose by forward kinematics needs a URDF and an EE frame: "
            "pass --robot URDF --ee-frame NAME (meta/rain has no robot entry)"
        )
    path = resolve_urdf(str(urdf))
    joints = source.joints or tuple(robot.get("arm_joints", ()))
    pin = require("pinocchio")
    full = pin.buildModelFromUrdf(str(path))
    names = [full.names[i] for i in range(1, full.njoints)]
    unknown = [j for j in joints if j not in names]
    if unknown:
        raise ConfigError(f"joints {unknown} are not in {path}; its joints: {names}")
    locked = tuple(n for n in names if joints and n not in joints)
    return RobotModel.from_urdf(path, ee_frame=str(ee_frame), locked_joints=locked)


def _joint_columns(model: RobotModel, state_names: list[str] | None, width: int) -> list[int]:
    if state_names and all(j in state_names for j in model.joint_names):
        return [state_names.index(j) for j in model.joint_names]
    if width < model.nq:
        raise DatasetError(f"observation.state has {width} values; the robot has {model.nq} joints")
    return list(range(model.nq))


def continuous_quaternions(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip signs of (T, 4) quaternions so consecutive ones lie in the same hemisphere."""
    out = np.array(quat, dtype=np.float64)
    for t in range(1, len(out)):
        if float(out[t] @ out[t - 1]) < 0.0:
            out[t] = -out[t]
    return out


class EEPoser:
    """Computes ``label.ee_pose`` for episodes of one dataset (the model is built once).

    Args:
        source: Where the pose comes from.
        robot: ``meta/rain`` ``robot`` entry (fallback URDF, EE frame, joint names).
        state_names: Names of the ``observation.state`` components, to find the arm joints.
    """

    def __init__(
        self, source: EESource, robot: dict[str, Any], state_names: list[str] | None = None
    ) -> None:
        self.source = source
        self.model = robot_model(source, robot) if source.kind == "fk" else None
        self.state_names = state_names

    def __call__(self, state: NDArray[np.floating[Any]]) -> NDArray[np.float64]:
        """EE poses (T, 7) of one episode's ``observation.state`` (T, S).

        Quaternions are (x, y, z, w), sign-continuous along the episode.
        """
        state = np.asarray(state, dtype=np.float64)
        if self.model is None:
            o = self.source.state_offset
            if state.shape[1] < o + 6:
                raise DatasetError(
                    f"observation.state has {state.shape[1]} values; an EE pose "
                    f"at offset {o} needs {o + 6}"
                )
            quat = Rotation.from_rotvec(state[:, o + 3 : o + 6]).as_quat()
            out = np.concatenate([state[:, o : o + 3], quat], axis=1)
        else:
            cols = _joint_columns(self.model, self.state_names, state.shape[1])
            out = np.empty((len(state), 7))
            for t, q in enumerate(state[:, cols]):
                pos, quat = self.model.fk(q)
                out[t, :3], out[t, 3:] = pos, quat
        out[:, 3:] = continuous_quaternions(out[:, 3:])
        return out
