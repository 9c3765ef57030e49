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
from examples.joint_controller import JointPositionController
from examples.sim import CAMERAS, TabletopSim
from rrs.errors import ConfigError, choice_error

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
            self.controller = JointPositionController(sim, self.space)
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

    def retreat(self, *, hold_steps: int = 4, lift_steps: int = 10, speed: float = 0.1) -> None:
        """What the demonstrator does before it is judged: keep the gripper as commanded
        for ``hold_steps`` frames (a release finishes opening), then lift straight up for
        ``lift_steps`` frames of ``speed * 0.05`` m (0.1: 5 mm a frame, an EE-delta action of
        0.1). The goal is judged after every step."""
        self.hold(hold_steps)
        grip = self._gripper_command()
        if self.space.kind != "joint_absolute":
            for _ in range(lift_steps):
                self.step(np.array([0, 0, speed, 0, 0, 0, grip]))
            return
        from rrs.ik import solve_ik

        robot = self._robot()
        q = self.last_action[:-1] if self.last_action is not None else self.sim.arm_q
        pos, quat = robot.fk(q)
        for k in range(1, lift_steps + 1):
            q = solve_ik(robot, pos + [0.0, 0.0, speed * 0.05 * k], quat, q,
                         q_posture=scene.HOME_Q).q  # fmt: skip
            self.step(np.append(q, grip))

    def hold(self, steps: int) -> None:
        """Keep the commanded pose and gripper for ``steps`` frames (the goal is judged)."""
        for _ in range(steps):
            if self.space.kind == "joint_absolute":
                q = self.last_action[:-1] if self.last_action is not None else self.sim.arm_q
                self.step(np.append(q, self._gripper_command()))
            else:
                self.step(np.array([0, 0, 0, 0, 0, 0, self._gripper_command()]))

    def _gripper_command(self) -> float:
        """The last action's gripper value (the action space's "open" before any action)."""
        return self.space.gripper_open if self.last_action is None else float(self.last_action[-1])

    def _robot(self) -> Any:
        """The Panda's kinematics (loaded once, for the joint-space lift)."""
        if not hasattr(self, "_kinematics"):
            from rrs.robot import RobotModel

            self._kinematics = RobotModel.panda()
        return self._kinematics
