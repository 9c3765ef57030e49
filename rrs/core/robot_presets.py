"""The robots the toolkit knows by name, and how a preset takes a user's field overrides.

``panda`` is the embedded MuJoCo default (radians, finger width in m); ``so101`` is a
``lerobot-record`` SO-101 follower with ``use_degrees`` (degrees, URDF rad = deg2rad,
gripper 0 closed .. 100 open). A URDF written ``example-robot-data:<path>`` is ``<path>``
under the installed ``example-robot-data`` package's ``robots/`` folder.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from rrs.core.robot_spec import RobotSpec
from rrs.core.urdf_paths import ERD_PREFIX

__all__ = ["PRESETS", "ROBOT_ALIASES", "ROBOT_PRESETS", "override"]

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


def override(base: RobotSpec, given: dict[str, Any]) -> RobotSpec:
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
