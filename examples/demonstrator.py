"""The scripted demonstrator: executes a :class:`~examples.tasks.Task` in the simulator.

Each subtask becomes straight-line motions planned from the simulator's current state
(:mod:`examples.motions`), executed as joint position targets with velocity feed-forward
at 500 Hz. Every 25th physics step is a dataset frame. The recorded action of frame k is
the change of the *commanded* EE pose from frame k to k + 1 in LIBERO's convention, so
integrating the actions reproduces the commanded path and the measured EE follows it
within the controller's tracking error.

With a perturbation (:mod:`examples.perturbation`, DART) the executed targets are the plan
plus an Ornstein-Uhlenbeck offset, driven during full-speed transfers and decaying during
slow approaches and dwells; the recorded state is the perturbed one and the recorded
joint-absolute action the clean plan, the way back to it.

Subtask boundaries follow the conventions of docs/data-contract.md: a subtask spans from the
end of the previous one to the end of its interaction; the interaction frame is where the
gripper command closes (grasp) or opens (release), or the drawer reaches its closed
position.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from examples import scene
from examples.motions import JointMotion, MotionError, MotionPlanner, top_down
from examples.operator import SCRIPT, OperatorStyle
from examples.perturbation import OrnsteinUhlenbeck
from examples.sim import CAMERAS, CameraFrame, TabletopSim
from examples.tasks import Layout, SubtaskSpec, Task
from rrs.core.actions import ee_delta_actions
from rrs.core.errors import ConfigError, RainError
from rrs.core.robot import RobotModel

LIFT_HEIGHT = 0.16  # m, TCP height for transfers
GRASP_Z_MAX = 0.025  # m, highest TCP height of a grasp (lower for flat objects)
RELEASE_DROP = 0.012  # m, the held object's bottom above the plate at the release
PUSH_Z, PUSH_STANDOFF = 0.04, 0.008  # m, TCP height of a drawer push; fingertip stand-off
OPEN, CLOSED = -1.0, 1.0


class _RendersViews(Protocol):
    """A scene that renders a camera (``TabletopSim``, ``So101Sim``)."""

    def render(self, camera: str, size: int) -> CameraFrame: ...

    def render_rgb(self, camera: str, size: int) -> NDArray[np.uint8]: ...


class DemoStatus(enum.Enum):
    """Outcome of one scripted attempt."""

    SUCCESS = "success"
    PLANNING_FAILED = "planning_failed"
    TASK_FAILED = "task_failed"


@dataclass
class Frame:
    """What one recorded frame holds before it is written."""

    state: NDArray[np.float32]
    sim_state: NDArray[np.float64]
    cmd_pose: tuple[NDArray[np.float64], NDArray[np.float64]]
    cmd_q: NDArray[np.float64]
    gripper: float
    drawer_opening: float
    rgb: dict[str, NDArray[np.uint8]] = field(default_factory=dict)
    instances: dict[str, NDArray[np.uint8]] = field(default_factory=dict)

    def render_views(self, sim: _RendersViews, cameras: tuple[str, ...], size: int, *,
                     segmentation: bool = True) -> float:  # fmt: skip
        """Render every camera of ``sim`` into ``rgb`` (and ``instances``: ``segmentation``).

        Args:
            sim: A scene at the state this frame stores (``forward`` already called).
            cameras: Camera names.
            size: Image side (px).

        Returns:
            Seconds spent rendering (wall clock), for benchmarks.
        """
        t0 = time.perf_counter()
        for cam in cameras:
            if segmentation:
                view = sim.render(cam, size)
                self.rgb[cam], self.instances[cam] = view.rgb, view.instances
            else:
                self.rgb[cam] = sim.render_rgb(cam, size)
        return time.perf_counter() - t0


@dataclass(frozen=True)
class SubtaskRecord:
    """Ground-truth boundaries of one executed subtask (episode-local frames, inclusive)."""

    spec: SubtaskSpec
    start: int
    end: int
    interaction_frame: int
    held_object: str


@dataclass
class Episode:
    """A finished attempt: status, frames, actions (T, 7) and the subtask table."""

    task: Task
    layout: Layout
    status: DemoStatus
    reason: str = ""
    frames: list[Frame] = field(default_factory=list)
    actions: NDArray[np.float32] = field(default_factory=lambda: np.zeros((0, 7), np.float32))
    subtasks: list[SubtaskRecord] = field(default_factory=list)


class Demonstrator:
    """Runs tasks in a :class:`TabletopSim` and records frames.

    Args:
        sim: The simulator (owned by the caller).
        render_size: Image size in pixels, or ``None`` to skip rendering (physics only).
        action_space: The EE-delta convention of the recorded actions.
        style: How the operator works the gripper.
        segmentation: Whether frames get instance-id maps too (a second render pass).
    """

    def __init__(self, sim: TabletopSim, *, render_size: int | None,
                 action_space: ActionSpace | None = None,
                 style: OperatorStyle = SCRIPT, segmentation: bool = True) -> None:  # fmt: skip
        self.sim = sim
        self.style = style
        self._open = style.command(style.open_fraction, OPEN, CLOSED)
        self._release_open = style.command(style.release_fraction, OPEN, CLOSED)
        self.robot = RobotModel.panda()
        self.render_size = render_size
        self.segmentation = segmentation
        self.space = action_space or ActionSpace()
        rate = 1.0 / sim.model.opt.timestep
        self.planner = MotionPlanner(self.robot, rate=rate, posture=scene.HOME_Q)
        self._frames: list[Frame] = []
        self._step = 0
        self._q = scene.HOME_Q.copy()
        self._grip = self._open
        self._recording = True
        self._noise: OrnsteinUhlenbeck | None = None
        self.render_seconds = 0.0  # time spent rendering, for benchmarks

    # -- execution ------------------------------------------------------------------------
    @property
    def frame(self) -> int:
        """Index of the next frame to be recorded."""
        return len(self._frames)

    def _record(self) -> None:
        sim = self.sim
        sim.forward()  # images and predicates must describe the state being stored
        frame = Frame(state=sim.robot_state(), sim_state=sim.get_state(),
                      cmd_pose=self.robot.fk(self._q), cmd_q=self._q.copy(), gripper=self._grip,
                      drawer_opening=sim.drawer_opening)  # fmt: skip
        if self.render_size is not None:
            self.render_seconds += frame.render_views(sim, CAMERAS, self.render_size,
                                                      segmentation=self.segmentation)
        self._frames.append(frame)

    def _execute(self, motion: JointMotion, gripper: float, *, drive: float = 0.0) -> None:
        motion = motion.padded(self.sim.substeps)
        self._grip = gripper
        for q, qd in zip(motion.q, motion.qd, strict=True):
            if self._recording and self._step % self.sim.substeps == 0:
                self._q = q
                self._record()
            self._q = q
            executed = q if self._noise is None else q + self._noise.step(drive)
            self.sim.command(executed, qd, gripper)
            self.sim.step()
            self._step += 1

    def _line(self, pos: NDArray[np.float64], quat: NDArray[np.float64], gripper: float,
              slow: float = 1.0) -> None:  # fmt: skip
        drive = 1.0 if slow >= 1.0 else 0.0  # perturb transfers, recover on approaches
        self._execute(self.planner.line(self._q, pos, quat, slow=slow), gripper, drive=drive)

    def _dwell(self, seconds: float, gripper: float) -> None:
        steps = round(seconds * self.sim.fps) * self.sim.substeps
        self._execute(JointMotion.hold(self._q, steps), gripper)

    def _ee(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self.robot.fk(self._q)

    # -- subtasks -------------------------------------------------------------------------
    def _grasp(self, obj: str) -> int:
        spec = scene.object_spec(obj)
        p = self.sim.body_pos(obj)
        yaw = Rotation.from_quat(np.roll(self.sim.data.body(obj).xquat, -1)).as_euler("xyz")[2]
        yaw = (yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4
        quat = top_down(yaw)
        z = min(spec.half_height, GRASP_Z_MAX)
        self._lift(self._open, only_up=True)  # retreat straight up before moving across
        self._line(np.array([p[0], p[1], LIFT_HEIGHT]), quat, self._open)
        self._line(np.array([p[0], p[1], z]), quat, self._open, slow=0.4)
        st = self.style
        if st.stage_fraction is not None:  # close part way, pause with the arm still
            part = st.command(st.open_fraction - st.stage_fraction, OPEN, CLOSED)
            self._dwell(0.3 + st.stage_pause_s, part)
        interaction = self.frame
        self._dwell(0.6, CLOSED)
        return interaction

    def _lift(self, gripper: float, *, only_up: bool = False) -> None:
        """Move straight to the transfer height (``only_up``: only from below it, by more
        than 1 cm). Already there (within 1 mm; a state :meth:`perform` may start from), no
        motion is needed."""
        pos, quat = self._ee()
        if abs(pos[2] - LIFT_HEIGHT) < 1e-3 or (only_up and pos[2] >= LIFT_HEIGHT - 0.01):
            return
        self._line(np.array([pos[0], pos[1], LIFT_HEIGHT]), quat, gripper, slow=0.6)

    def _release(self, obj: str, region: str) -> int:
        quat = self._ee()[1]
        self._lift(CLOSED)
        if not self.sim.is_held(obj):
            raise _TaskFailure(f"{obj} is not held after the lift")
        drop = RELEASE_DROP
        below = self.sim.ee_pose()[0][2] - (self.sim.body_pos(obj)[2]
                                             - scene.object_spec(obj).half_height)  # fmt: skip
        if region == "drawer":
            # centre of the part of the drawer that sticks out of the cabinet
            cx = (scene.drawer_front_x(self.sim.drawer_opening) + scene.CABINET_POS[0]
                  - scene.CABINET_HALF[0]) / 2
            x, y, floor = cx, scene.CABINET_POS[1], scene.DRAWER_FLOOR_Z
            quat = top_down(0.0) if abs(_yaw(quat)) < np.pi / 4 else quat
        else:
            x, y = self.sim.body_pos(region)[:2]
            floor = 2 * scene.PLATE_HALF_HEIGHT
        self._line(np.array([x, y, LIFT_HEIGHT]), quat, CLOSED)
        self._line(np.array([x, y, floor + below + drop]), quat, CLOSED, slow=0.4)
        interaction = self.frame
        self._dwell(0.5, self._release_open)
        if self.style.close_after_release:  # up and away, then the empty gripper closes
            self._lift(self._release_open)
            self._dwell(0.4, CLOSED)
        return interaction

    def _close_drawer(self) -> int:
        self._lift(self._grip)
        front = scene.drawer_front_x(0.0)
        y, z, quat = scene.CABINET_POS[1], PUSH_Z, top_down(0.0)  # hand clears the top
        start = scene.drawer_front_x(self.sim.drawer_opening) - 0.05
        first = self.frame
        self._line(np.array([start, y, LIFT_HEIGHT]), quat, CLOSED)
        self._line(np.array([start, y, z]), quat, CLOSED, slow=0.5)
        # fingertips (8.75 mm half-thickness) stop where the closed front face will be
        self._line(np.array([front - PUSH_STANDOFF, y, z]), quat, CLOSED, slow=0.3)
        self._dwell(0.25, CLOSED)
        closed = [i for i in range(first, self.frame)
                  if self._frames[i].drawer_opening <= scene.DRAWER_CLOSED_TOL]  # fmt: skip
        if not closed:
            raise _TaskFailure(f"drawer still open by {self.sim.drawer_opening:.3f} m")
        return closed[0]

    # -- the episode ----------------------------------------------------------------------
    def perform(self, spec: SubtaskSpec, state: NDArray[np.float64]) -> tuple[list[Frame], int]:
        """From a recorded simulator state (``label.sim_state``), do one subtask as :meth:`run`
        would: the frames it records (frame 0 is ``state``) and its interaction frame.

        Raises:
            MotionError: No motion reaches the target.
            RainError: The simulator judged the subtask failed (e.g. nothing held to release).
        """
        self.sim.set_state(state)
        self._noise, self._recording = None, True
        self._frames, self._step, self._q = [], 0, self.sim.arm_q.copy()
        self._grip = CLOSED if spec.action_type == "release" else self._open
        try:
            if spec.action_type == "grasp":
                inter = self._grasp(spec.target)
            elif spec.action_type == "release":
                inter = self._release(spec.obj, spec.target)
            else:
                inter = self._close_drawer()
        except _TaskFailure as exc:
            raise RainError(f"{spec.action_type} {spec.target}: {exc}") from exc
        return self._frames, inter

    def run(self, task: Task, layout: Layout, *,
            noise: OrnsteinUhlenbeck | None = None) -> Episode:  # fmt: skip
        """Reset to ``layout``, execute ``task``, judge it; frames only matter on success.

        Args:
            task: What to do.
            layout: Where the objects start.
            noise: Offsets added to the executed joint targets (one step per physics step),
                or ``None`` for the clean plan. Joint-absolute labels only: the EE deltas of
                the commanded pose would not point back to the plan.
        """
        if noise is not None and self.space.kind != "joint_absolute":
            raise ConfigError("a perturbed demonstration needs joint-absolute actions "
                              f"(this demonstrator records {self.space.kind})")  # fmt: skip
        self.sim.reset(layout)
        self._noise = noise
        self._frames, self._step, self._q = [], 0, scene.HOME_Q.copy()
        self._grip, self._recording = self._open, True
        episode = Episode(task=task, layout=layout, status=DemoStatus.SUCCESS)
        try:
            self._dwell(0.3, self._open)
            for st in task.subtasks:
                start = episode.subtasks[-1].end + 1 if episode.subtasks else 0
                if st.action_type == "grasp":
                    inter, held = self._grasp(st.target), ""
                elif st.action_type == "release":
                    inter, held = self._release(st.obj, st.target), st.obj
                else:
                    inter, held = self._close_drawer(), ""
                episode.subtasks.append(SubtaskRecord(st, start, self.frame - 1, inter, held))
            final_pose, final_q = self._ee(), self._q.copy()
            self._recording = False
            pos, quat = final_pose
            self._line(np.array([pos[0], pos[1], LIFT_HEIGHT]), quat, self._grip, slow=0.6)
            self._dwell(0.5, self._grip)
            _judge(self.sim, task)
        except MotionError as exc:
            episode.status, episode.reason = DemoStatus.PLANNING_FAILED, str(exc)
            return episode
        except _TaskFailure as exc:
            episode.status, episode.reason = DemoStatus.TASK_FAILED, str(exc)
            return episode
        episode.frames = self._frames
        if self.space.kind == "joint_absolute":
            episode.actions = joint_actions(self._frames, final_q, self.space)
            return episode
        poses = [f.cmd_pose for f in self._frames] + [final_pose]
        grip = np.array([f.gripper for f in self._frames])
        actions = ee_delta_actions(np.array([p for p, _ in poses]), np.array([q for _, q in poses]),
                                   grip, space=self.space)  # fmt: skip
        if actions.saturation.saturated:
            episode.status = DemoStatus.TASK_FAILED
            episode.reason = f"actions saturate at frames {actions.saturation.steps.tolist()}"
            episode.frames = []
            return episode
        episode.actions = actions.actions.astype(np.float32)
        return episode


class _TaskFailure(Exception):
    """Internal: the simulator judged a subtask as failed."""


def joint_actions(frames: list[Frame], final_q: NDArray[np.float64],
                  space: ActionSpace) -> NDArray[np.float32]:  # fmt: skip
    """Joint-absolute actions (T, 8): the commanded joints of frame k + 1 (rad) and the
    commanded finger width (m) of frame k (the command -1 open .. 1 closed as
    ``space.gripper_open`` .. ``gripper_closed``); the last frame's joints are the final
    commanded joints."""
    q = np.array([f.cmd_q for f in frames[1:]] + [final_q])
    cmd = (np.array([f.gripper for f in frames]) - OPEN) / (CLOSED - OPEN)
    grip = space.gripper_open + cmd * (space.gripper_closed - space.gripper_open)
    return np.column_stack([q, grip]).astype(np.float32)


def _yaw(quat: NDArray[np.float64]) -> float:
    return float((Rotation.from_quat(quat) * Rotation.from_euler("x", np.pi).inv()).as_rotvec()[2])


def _judge(sim: TabletopSim, task: Task) -> None:
    """Raise :class:`_TaskFailure` unless every placing/closing effect holds at the end."""
    for st in task.subtasks:
        if st.action_type != "grasp" and not sim.subtask_done(st.action_type, st.target, st.obj):
            raise _TaskFailure(f"{st.action_type} {st.obj or ''} -> {st.target} does not hold "
                               "at the end")  # fmt: skip
