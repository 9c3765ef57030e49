"""Joint-absolute datasets in ``rrs augment``: the robot, its joints' columns and units.

A joint-absolute dataset records ``action`` as joint targets (the arm joints in the
dataset's units, e.g. degrees for an SO-101 ``lerobot-record`` session, then the gripper in
its own units). Augment needs, per episode, the arm joints of ``observation.state`` in URDF
radians (the IK seed and the reference's joints) and a way back from the synthesised joint
targets (rad) to the dataset's own action columns. The robot comes from ``meta/rain``'s
``robot`` entry (:class:`rrs.core.robots.RobotSpec`); its joints are matched to the features'
component names (:func:`rrs.core.joint_names.match_joints`), never by position.

:class:`JointSpace` is frozen and picklable (it is sent to worker processes); its
:meth:`JointSpace.model` builds the pinocchio model once per process.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.lerobot_info import LeRobotInfo
from rrs.core.errors import DatasetError
from rrs.core.robot import RobotModel


@dataclass(frozen=True)
class JointSpace:
    """How the arm's joints sit in ``observation.state`` and ``action``.

    Attributes:
        spec: The ``robot`` entry of ``meta/rain`` (JSON-ready dict of a RobotSpec).
        state_arm: Column of each arm joint in ``observation.state`` (n,).
        action_arm: Column of each arm joint in ``action`` (n,).
        action_gripper: Column of the gripper in ``action``.
        action_dim: Width A of ``action``.
    """

    spec: dict[str, Any]
    state_arm: tuple[int, ...]
    action_arm: tuple[int, ...]
    action_gripper: int
    action_dim: int

    @property
    def robot(self) -> Any:
        """The :class:`rrs.core.robots.RobotSpec` (read once: it parses the URDF)."""
        return _spec(self._key())

    def model(self) -> RobotModel:
        """The arm's kinematics (arm joints free, every other joint locked), cached."""
        return _model(self._key())

    def _key(self) -> tuple[tuple[str, Any], ...]:
        return tuple(sorted((k, _hashable(v)) for k, v in self.spec.items()))

    def state_joints(self, state: NDArray[Any]) -> NDArray[np.float64]:
        """Arm joints of ``observation.state`` rows (T, S) in URDF radians (T, n)."""
        return self.robot.arm_to_rad(np.asarray(state, np.float64)[:, list(self.state_arm)])

    def actions_to_rad(self, actions: NDArray[Any]) -> NDArray[np.float64]:
        """``action`` rows (T, A) -> (T, n + 1): arm joint targets (rad), then the gripper."""
        a = np.asarray(actions, np.float64)
        arm = self.robot.arm_to_rad(a[:, list(self.action_arm)])
        return np.hstack([arm, a[:, [self.action_gripper]]])

    def actions_from_rad(self, actions: NDArray[Any]) -> NDArray[np.float64]:
        """(T, n + 1) joint targets (rad) + gripper -> ``action`` rows (T, A), dataset units."""
        a = np.asarray(actions, np.float64)
        out = np.zeros((len(a), self.action_dim))
        out[:, list(self.action_arm)] = self.robot.arm_from_rad(a[:, :-1])
        out[:, self.action_gripper] = a[:, -1]
        return out


def _hashable(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


@functools.lru_cache(maxsize=4)
def _spec(items: tuple[tuple[str, Any], ...]) -> Any:
    from rrs.core.robots import spec_from_dict

    return spec_from_dict({k: list(v) if isinstance(v, tuple) else v for k, v in items})


@functools.lru_cache(maxsize=4)
def _model(items: tuple[tuple[str, Any], ...]) -> RobotModel:
    return RobotModel.from_spec(_spec(items))


def joint_space_of(info: LeRobotInfo, robot: dict[str, Any]) -> JointSpace:
    """The joint layout of a joint-absolute dataset.

    Args:
        info: ``meta/info.json`` (the features' component ``names``).
        robot: ``meta/rain`` ``robot`` entry.

    Raises:
        DatasetError: No robot entry, or a joint without a component (names both sides).
    """
    from rrs.core.joint_names import match_joints
    from rrs.core.robots import spec_from_dict

    if not robot:
        raise DatasetError(
            "a joint-absolute dataset needs its robot in meta/rain (annotate it with "
            "rrs annotate --robot panda|so101|URDF)"
        )
    spec = spec_from_dict(robot)
    state = match_joints(spec, _names(info, schema.STATE), feature=schema.STATE)
    action = match_joints(
        spec, _names(info, schema.ACTION), feature=schema.ACTION, require_gripper=True
    )
    if action.gripper is None:
        raise DatasetError(f"robot {spec.name!r}: action has no gripper component")
    return JointSpace(
        spec=spec.to_dict(),
        state_arm=tuple(state.arm),
        action_arm=tuple(action.arm),
        action_gripper=int(action.gripper),
        action_dim=info.feature(schema.ACTION).shape[0],
    )


def _names(info: LeRobotInfo, key: str) -> list[str] | None:
    feature = info.features.get(key)
    return (list(feature.names) or None) if feature is not None else None


def joint_limits(
    js: JointSpace, joints: list[NDArray[np.float64]], fps: float, *, percentile: float
) -> tuple[Any, Any]:
    """Joint TOPP-RA limits and the joint checks' tolerances for a run.

    Velocity: the URDF's limits. Acceleration: the ``percentile`` of every episode's
    joint accelerations (rad/s^2, per joint) of the recorded commands (the chunk continues
    them), floored at 10 % of and capped at the robot's acceleration limits
    (:func:`rrs.core.limits.joint_limits_from_demos`).

    Args:
        js: The joint layout.
        joints: Per episode, the recorded arm commands (T, n), rad.
        fps: Dataset rate, Hz.
        percentile: Percentile of the data-derived accelerations.

    Returns:
        (:class:`rrs.core.timing.JointLimitsVA`,
        :class:`validators.joint_trajectory.JointTolerances`).
    """
    from rrs.core.limits import joint_limits_from_demos
    from rrs.core.timing import JointLimitsVA
    from validators.joint_trajectory import JointTolerances

    model = js.model()
    lim = model.limits
    robot = JointLimitsVA(lim.velocity, lim.acceleration)
    data = joint_limits_from_demos(joints, fps, robot=robot, percentile=percentile)
    va = JointLimitsVA(np.asarray(lim.velocity, float), np.asarray(data.acceleration, float))
    tol = JointTolerances(
        lower=np.asarray(lim.lower, float),
        upper=np.asarray(lim.upper, float),
        velocity=va.velocity,
        acceleration=va.acceleration,
        fps=fps,
    )
    return va, tol
