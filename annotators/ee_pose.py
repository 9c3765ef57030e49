"""EE pose per frame: forward kinematics of the follower's joints, or the dataset's EE state.

``label.ee_pose`` is (T, 7): position (m) and quaternion (x, y, z, w) of the EE frame in
the robot base frame. Two sources:

- ``"fk"``: pinocchio forward kinematics of the arm joints in ``observation.state`` (the
  follower). The robot is a :class:`rrs.core.robots.RobotSpec` (``--robot``, else ``meta/rain``
  ``robot``, else lerobot's ``robot_type``, :func:`dataset_robot`). Its joints are found by
  name (:func:`rrs.core.joint_names.match_joints`), never by position, and converted from the
  dataset's units (degrees for an SO-101 recording) to URDF radians before FK.
- ``"state"``: the state records the EE pose LIBERO-style: position (3) then axis-angle (3)
  starting at ``state_offset``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core.errors import ConfigError, DatasetError, choice_error
from rrs.core.joint_names import JointColumns, match_joints
from rrs.core.orientation import continuous_quaternions
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS, ROBOT_ALIASES, RobotSpec, resolve_robot, spec_from_dict

EE_SOURCES = ("fk", "state")


@dataclass(frozen=True)
class EESource:
    """Where the EE pose comes from.

    Attributes:
        kind: ``"fk"`` or ``"state"``.
        state_offset: For ``"state"``: index of the EE x in ``observation.state``.
    """

    kind: str = "fk"
    state_offset: int = 0

    def __post_init__(self) -> None:
        if self.kind not in EE_SOURCES:
            raise choice_error("ee_source", self.kind, EE_SOURCES)
        if self.state_offset < 0:
            raise ConfigError(f"state_offset={self.state_offset}: must be >= 0")


def dataset_robot(
    given: RobotSpec | None, recorded: dict[str, Any], robot_type: str | None
) -> RobotSpec | None:
    """The dataset's robot: ``given``, else the ``meta/rain`` entry, else a preset named
    by lerobot's ``robot_type`` (``so101_follower`` -> ``so101``), else ``None``."""
    if given is not None:
        return given
    if recorded:
        return spec_from_dict(recorded)
    name = ROBOT_ALIASES.get(robot_type or "", robot_type or "")
    return resolve_robot(name) if name in PRESETS else None


class EEPoser:
    """Computes ``label.ee_pose`` for episodes of one dataset (the model is built once).

    Args:
        source: Where the pose comes from.
        robot: The robot (required for ``"fk"``).
        state_names: Component names of ``observation.state`` (lerobot ``names``).

    Raises:
        ConfigError: FK without a robot.
        DatasetError: A robot joint with no state component (both sides listed).
    """

    def __init__(
        self, source: EESource, robot: RobotSpec | None, state_names: list[str] | None = None
    ) -> None:
        self.source = source
        self.robot = robot
        self.model: RobotModel | None = None
        self.columns: JointColumns | None = None
        if source.kind == "fk":
            if robot is None:
                raise ConfigError(
                    "EE pose by forward kinematics needs the robot: pass --robot "
                    f"({', '.join(sorted(PRESETS))}, a URDF with --ee-frame, or a robot file); "
                    "the dataset has no meta/rain robot entry or known robot_type"
                )
            self.columns = match_joints(robot, state_names, feature="observation.state")
            self.model = RobotModel.from_spec(robot)

    def joints_rad(self, state: NDArray[Any]) -> NDArray[np.float64]:
        """The follower's arm joints (T, n_arm) in URDF radians, from the state (T, S)."""
        if self.columns is None or self.robot is None:
            raise ConfigError("joints_rad needs an FK source with a robot")
        return self.robot.arm_to_rad(self.columns.arm_values(state))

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
            out = np.empty((len(state), 7))
            rot = np.empty((len(state), 3, 3))
            for t, q in enumerate(self.joints_rad(state)):
                out[t, :3], rot[t] = self.model.fk_se3(q)
            if len(state):  # one conversion for the episode, not one per frame
                out[:, 3:] = Rotation.from_matrix(rot).as_quat()
        out[:, 3:] = continuous_quaternions(out[:, 3:])
        return out
