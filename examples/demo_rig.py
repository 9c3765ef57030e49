"""The arms ``rrs demo-data`` can record: simulator, demonstrator, layouts and conventions.

A :class:`Rig` gathers what differs between the embedded scenes: the Franka Panda tabletop
(:mod:`examples.scene`, 20 Hz, cameras ``agentview``/``wrist``, EE-delta or joint-absolute
actions in radians) and the SO-101 tabletop (:mod:`examples.so101_scene`, 30 Hz, cameras
``front``/``wrist``, joint-absolute actions as ``lerobot-record`` writes them: degrees and
``gripper.pos`` 0..100, the leader arm as ``action``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import ConfigError, choice_error
from rrs.core.robots import PRESETS, RobotSpec

#: ``rrs demo-data --action-space`` choices (:meth:`Rig.action_space`): EE deltas (LIBERO's)
#: or joint-absolute targets.
ACTION_SPACES: tuple[str, ...] = ("ee_delta", "joint")


@dataclass(frozen=True)
class Rig:
    """One embedded scene.

    Attributes:
        robot: The arm's description (recorded as the ``meta/rain`` robot entry).
        robot_type: lerobot's ``robot_type`` of the dataset.
        cameras: Camera names (``observation.images.<name>``).
        families: Task families the scene supports (the first ones are the default).
        joint_space: The joint-absolute action convention.
        new_sim: Builds the simulator.
        new_demonstrator: ``(sim, render_size, action_space, operator style,
            segmentation) -> demonstrator``.
        sample_layout: ``rng -> Layout``.
        scene_spec: Builds the scene's ``MjSpec`` (exported with the dataset).
        ee_body: The body of the EE frame (mount of wrist cameras).
    """

    robot: RobotSpec
    robot_type: str
    cameras: tuple[str, ...]
    families: tuple[str, ...]
    joint_space: ActionSpace
    new_sim: Callable[[], Any]
    new_demonstrator: Callable[[Any, int, ActionSpace, Any, bool], Any]
    sample_layout: Callable[[np.random.Generator], Any]
    scene_spec: Callable[[], Any]
    ee_body: str
    ee_delta: bool = True

    @property
    def joint_names(self) -> list[str]:
        """Component names of ``observation.state`` and joint-absolute ``action``."""
        return [*self.robot.joint_features, self.robot.gripper_feature]

    def action_space(self, kind: str) -> ActionSpace:
        """The convention of ``kind`` (``"ee_delta"`` or ``"joint"``) for this arm."""
        if kind == "joint":
            return self.joint_space
        if not self.ee_delta:
            raise ConfigError(f"--robot {self.robot.name} records joint-absolute actions only "
                              "(--action-space joint)")  # fmt: skip
        return ActionSpace()


def _joint_space(spec: RobotSpec) -> ActionSpace:
    """Joint-absolute actions in the robot's own units, its gripper's open/closed values."""
    return ActionSpace(kind="joint_absolute", pos_scale=1.0, rot_scale=1.0,
                       gripper_open=spec.gripper_open,
                       gripper_closed=spec.gripper_closed)  # fmt: skip


def _panda() -> Rig:
    from examples import scene
    from examples.demonstrator import Demonstrator
    from examples.sim import CAMERAS, TabletopSim
    from examples.tasks import FAMILIES, sample_layout

    spec = PRESETS["panda"]
    return Rig(
        robot=spec, robot_type="franka_panda", cameras=CAMERAS, families=FAMILIES,
        joint_space=_joint_space(spec),
        new_sim=TabletopSim,
        new_demonstrator=lambda sim, size, space, style, seg: Demonstrator(
            sim, render_size=size, action_space=space, style=style, segmentation=seg),
        sample_layout=sample_layout, scene_spec=scene.build_spec, ee_body=scene.EE_BODY,
    )  # fmt: skip


def _so101() -> Rig:
    from examples import so101_scene
    from examples.so101_demonstrator import So101Demonstrator
    from examples.so101_sim import CAMERAS, So101Sim
    from examples.so101_tasks import FAMILIES, sample_layout

    spec = PRESETS["so101"]
    return Rig(
        robot=spec, robot_type="so101_follower", cameras=CAMERAS, families=FAMILIES,
        joint_space=_joint_space(spec),
        new_sim=So101Sim,
        new_demonstrator=lambda sim, size, space, style, seg: So101Demonstrator(
            sim, render_size=size, style=style, segmentation=seg),
        sample_layout=sample_layout, scene_spec=so101_scene.build_spec,
        ee_body=so101_scene.EE_BODY, ee_delta=False,
    )  # fmt: skip


RIGS: dict[str, Callable[[], Rig]] = {"panda": _panda, "so101": _so101}


def get_rig(robot: str) -> Rig:
    """The rig of ``robot`` (``panda`` or ``so101``); raises listing the choices."""
    if robot not in RIGS:
        raise choice_error("robot", robot, tuple(RIGS))
    return RIGS[robot]()
