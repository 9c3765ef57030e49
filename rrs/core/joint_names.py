"""Dataset components matched to a robot's joints by name, as lerobot names them.

lerobot lists the components of a vector feature under ``names`` in ``meta/info.json``
(``["shoulder_pan.pos", ..., "gripper.pos"]`` for an SO-101). A robot joint ``j`` with
dataset feature name ``f`` (:attr:`rrs.core.robots.RobotSpec.joint_features`) is the component
named ``f``, else ``j``, else ``j.pos``; the gripper likewise, else the component
``gripper``. Nothing is matched by position: a joint with no
component is an error that lists the robot's joints and the feature's names.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import DatasetError
from rrs.core.robots import RobotSpec


@dataclass(frozen=True)
class JointColumns:
    """Where a robot's joints are in one vector feature.

    Attributes:
        feature: The feature (``observation.state``, ``action``).
        arm: Component index per arm joint, in ``spec.arm_joints`` order, shape (n_arm,).
        gripper: Component index of the gripper (``None``: the robot has none, or it is
            not in this feature and was not required).
    """

    feature: str
    arm: tuple[int, ...]
    gripper: int | None

    def arm_values(self, values: NDArray[Any]) -> NDArray[np.float64]:
        """The arm joints' columns of (T, D) values, (T, n_arm), in the dataset's units."""
        return np.asarray(values, dtype=np.float64)[:, list(self.arm)]

    def gripper_values(self, values: NDArray[Any]) -> NDArray[np.float64] | None:
        """The gripper column of (T, D) values, (T,), or ``None``."""
        if self.gripper is None:
            return None
        return np.asarray(values, dtype=np.float64)[:, self.gripper]


def _find(names: list[str], candidates: tuple[str, ...]) -> int | None:
    for c in candidates:
        if c in names:
            return names.index(c)
    return None


def match_joints(
    spec: RobotSpec,
    names: list[str] | None,
    *,
    feature: str = "observation.state",
    require_gripper: bool = False,
) -> JointColumns:
    """Match ``spec``'s joints to the component ``names`` of ``feature``.

    Args:
        spec: The robot.
        names: lerobot's ``names`` of the feature (``None``: the dataset gives none).
        feature: The feature's key, for messages.
        require_gripper: Whether a robot gripper without a component is an error.

    Raises:
        DatasetError: The feature has no names, or a joint has no component (the message
            lists the robot's joints with their expected names and the feature's names).
    """
    if not names:
        raise DatasetError(
            f"{feature} has no component names in meta/info.json, so the robot's joints "
            f"{list(spec.joint_features)} cannot be matched by name; give the feature's names "
            "(lerobot `names`) or a robot whose joint_features are the dataset's names"
        )
    names = [str(n) for n in names]
    arm, missing = [], []
    for joint, feat in zip(spec.arm_joints, spec.joint_features, strict=True):
        i = _find(names, (feat, joint, f"{joint}.pos"))
        if i is None:
            missing.append(feat)
        else:
            arm.append(i)
    grip = None
    if spec.gripper_feature or spec.gripper_joint:
        g = spec.gripper_joint
        names_of = (spec.gripper_feature, g, f"{g}.pos", "gripper")
        cands = tuple(c for c in names_of if c and c != ".pos")
        grip = _find(names, cands)
        if grip is None and require_gripper:
            missing.append(spec.gripper_feature or spec.gripper_joint)
    if missing:
        pairs = dict(zip(spec.arm_joints, spec.joint_features, strict=True))
        raise DatasetError(
            f"{feature}: no component for robot {spec.name!r} joint(s) {missing}. Robot joints "
            f"(URDF -> dataset name): {pairs}, "
            f"gripper {spec.gripper_joint!r} -> {spec.gripper_feature!r}; {feature} names: "
            f"{names}. Pass --joints/--joint-features (or a robot file) naming them"
        )
    return JointColumns(feature=feature, arm=tuple(arm), gripper=grip)
