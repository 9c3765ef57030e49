"""The tabletop scene as the subtask runner's environment (:class:`rain_model.runner.RainEnv`).

Observations are the dataset's: ``observation.images.<view>`` RGB (H, W, 3) uint8 per view
and ``observation.state`` (7 joint angles in rad + gripper width in m). Target masks come
from the simulator's segmentation of the registry's target, rendered with the same frame
as the images (``instances == INSTANCE_IDS[target]``), as the method does in simulation.
Actions go through the controller of the policy's action space: EE deltas through
:class:`examples.controller.EEDeltaController`, joint-absolute targets through
:class:`examples.joint_controller.JointPositionController`. After every action the
episode's success predicate is judged; once it is decided, :meth:`SimEnv.step` raises
:class:`EpisodeEnded` so the rollout stops at the first success, as LIBERO's does.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import ActionSpace
from examples import scene
from examples.controller import EEDeltaController
from examples.evaluation.splits import EpisodeSpec
from examples.evaluation.success import Outcome, judge
from examples.evaluation.targets import interaction_point
from examples.joint_controller import JointPositionController
from examples.sim import CAMERAS, TabletopSim
from rrs.core.errors import ConfigError, choice_error
from rrs.core.ik import solve_ik
from rrs.core.robot import RobotModel

IMAGE_PREFIX = "observation.images."


class EpisodeEnded(Exception):  # noqa: N818 - a control-flow signal, not an error
    """Raised by :meth:`SimEnv.step` when the success predicate is decided."""


class SimEnv:
    """A :class:`TabletopSim` episode behind ``observe`` / ``target_masks`` / ``step``.

    Args:
        sim: The simulator (owned by the caller).
        views: Cameras to observe, in the policy's order.
        render_size: Square image size, pixels (the dataset's resolution).
        action_space: How actions are executed (default: LIBERO's EE deltas); the Panda's
            joint-absolute actions are in radians.
    """

    def __init__(self, sim: TabletopSim, *, views: Sequence[str] = CAMERAS, render_size: int = 64,
                 action_space: ActionSpace | None = None) -> None:  # fmt: skip
        unknown = [v for v in views if v not in CAMERAS]
        if unknown or not views:
            raise ConfigError(f"views {list(views)}: the scene's cameras are {list(CAMERAS)}")
        if not 16 <= render_size <= 640:
            raise ConfigError(f"render_size={render_size}: must be in 16..640 pixels")
        self.sim, self.views, self.render_size = sim, tuple(views), render_size
        self.space = action_space or ActionSpace()
        self.controller: EEDeltaController | JointPositionController
        if self.space.kind == "joint_absolute":
            self.controller = JointPositionController(sim, self.space, robot=RobotModel.panda())
        else:
            self.controller = EEDeltaController(sim, space=self.space)
        self.episode: EpisodeSpec | None = None
        self._instances: dict[str, NDArray[np.uint8]] = {}
        self.reset_counters()

    def reset_counters(self) -> None:
        """Zero the step, query and subtask counters and the outcome."""
        self.env_steps, self.queries, self.subtasks_reached = 0, 0, 0
        self.outcome: Outcome | None = None
        self.last_action: NDArray[np.float64] | None = None
        self._last_spec: Any = None

    def reset(self, episode: EpisodeSpec) -> None:
        """Place the episode's layout, the robot at home, and start a fresh commanded pose."""
        self.sim.reset(episode.layout)
        self.controller.reset()
        self.episode = episode
        self._instances = {}
        self.reset_counters()

    def observe(self) -> dict[str, Any]:
        """Images per view and ``observation.state`` (8,) of the current state."""
        obs: dict[str, Any] = {"observation.state": self.sim.robot_state()}
        for v in self.views:
            frame = self.sim.render(v, self.render_size)
            obs[IMAGE_PREFIX + v] = frame.rgb
            self._instances[v] = frame.instances
        return obs

    def target_masks(self, subtask: Any) -> Mapping[str, NDArray[np.float32]]:
        """Binary mask (H, W) per view of ``subtask.target`` in the last observation."""
        if subtask.target not in scene.INSTANCE_IDS:
            raise choice_error("target", subtask.target, tuple(scene.INSTANCE_IDS))
        if not self._instances:
            self.observe()
        key = (subtask.action_type, subtask.target)
        if self._last_spec is not None and key != self._last_spec:
            self.subtasks_reached += 1
        self._last_spec, self.queries = key, self.queries + 1
        tid = scene.INSTANCE_IDS[subtask.target]
        return {v: (ids == tid).astype(np.float32) for v, ids in self._instances.items()}

    def target_point(self, subtask: Any) -> NDArray[np.float64]:
        """The true interaction point (3,), m, of ``subtask`` now (privileged policies)."""
        return interaction_point(self.sim, subtask.action_type, subtask.target)

    def step(self, action: NDArray[np.float64]) -> None:
        """Execute one action (A,); raises :class:`EpisodeEnded` once the goal is decided."""
        if self.episode is None:
            raise ConfigError("call reset(episode) before step()")
        a = np.asarray(action, dtype=float)
        self.controller.step(a)
        self.env_steps += 1
        self.last_action = a
        self._instances = {}
        verdict = judge(self.sim, self.episode.success)
        if verdict is not None:
            self.outcome = verdict
            raise EpisodeEnded(verdict.value)

    def retreat(self, *, hold_steps: int = 4, lift_steps: int = 10, lift_m: float = 0.005) -> None:
        """What the demonstrator does before it is judged: keep the pose and the gripper as
        commanded for ``hold_steps`` frames (a release finishes opening), then lift the hand
        straight up ``lift_m`` metres a frame for ``lift_steps`` frames. The goal is judged
        after every step."""
        self.hold(hold_steps)
        held = self._hold_action()
        if self.space.kind != "joint_absolute":
            for _ in range(lift_steps):
                self.step(held + np.array([0, 0, lift_m / self.space.pos_scale, 0, 0, 0, 0]))
            return
        robot, q = self.controller.robot, held[:-1]
        pos, quat = robot.fk(q)
        for k in range(1, lift_steps + 1):
            q = solve_ik(robot, pos + [0.0, 0.0, lift_m * k], quat, q, q_posture=scene.HOME_Q).q
            self.step(np.append(q, held[-1]))

    def hold(self, steps: int) -> None:
        """Keep the commanded pose and gripper for ``steps`` frames (the goal is judged)."""
        for _ in range(steps):
            self.step(self._hold_action())

    def _hold_action(self) -> NDArray[np.float64]:
        """The action that keeps the last commanded pose and gripper (before any action: the
        arm where it is, the gripper open)."""
        last = self.last_action
        grip = self.space.gripper_open if last is None else float(last[-1])
        if self.space.kind == "joint_absolute":
            return np.append(self.sim.arm_q if last is None else last[:-1], grip)
        return np.array([0, 0, 0, 0, 0, 0, grip], dtype=float)
