"""The SO-101 scripted demonstrator: a "leader arm" trajectory that the follower executes.

Each subtask becomes straight-line EE motions (:class:`examples.motions.MotionPlanner`,
5-joint IK: position exact, orientation as far as the arm allows), timed by TOPP-RA at
the physics rate: that is the leader arm. The follower's servos are commanded with it and
lag it by about two frames. Every 20th physics step (30 Hz) is a frame recorded the way
``lerobot-record`` records an SO-101: ``observation.state`` is the follower's measured
joints (deg) and ``gripper.pos``, ``action`` the leader's at the same instant. The leader
closes and opens the gripper over 0.4 s, as a hand on the leader's trigger does.

Subtask boundaries follow DESIGN.md section 7 with interactions read from the follower:
a grasp's interaction frame is where the follower's gripper stops closing on the object,
a release's where it starts opening.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from examples import so101_scene as so
from examples.demonstrator import DemoStatus, Episode, Frame, SubtaskRecord
from examples.motions import JointMotion, MotionError, MotionPlanner, top_down
from examples.operator import SCRIPT, OperatorStyle
from examples.so101_sim import CAMERAS, So101Sim
from examples.tasks import Layout, Task
from rrs.core.robot import RobotModel

LIFT_HEIGHT = 0.075  # m, TCP height for transfers
GRIP_RAMP_S, GRIP_HOLD_S = 0.4, 0.4  # s: leader trigger travel, then a hold
MARGIN = 0.003  # m between the object and the fixed jaw before closing
STILL = 0.3  # gripper.pos per frame below which the follower's gripper is at rest


class _TaskFailure(Exception):
    """Internal: the simulator judged a subtask as failed."""


def grasp_yaw(obj_yaw: float, shape: str, pan: float) -> float:
    """Top-down yaw (rad) for grasping an object: of the object's symmetric grasp yaws,
    the one nearest the wrist's neutral (roll 0 points the closing axis back at the base,
    yaw = pan + pi), so wrist_roll stays far from its limits."""
    neutral = pan + np.pi
    if shape != "box":
        return float(neutral)
    k = np.round((neutral - obj_yaw) / (np.pi / 2))
    return float(obj_yaw + k * np.pi / 2)


class So101Demonstrator:
    """Runs tasks in a :class:`So101Sim` and records lerobot-style frames.

    Args:
        sim: The simulator (owned by the caller).
        render_size: Image size in pixels, or ``None`` to skip rendering.
        style: How the operator works the gripper.
        segmentation: Whether frames get instance-id maps too (a second render pass).
    """

    def __init__(self, sim: So101Sim, *, render_size: int | None,
                 style: OperatorStyle = SCRIPT, segmentation: bool = True) -> None:  # fmt: skip
        self.sim = sim
        self.style = style
        self._open = style.command(style.open_fraction, so.GRIPPER_OPEN_POS, so.GRIPPER_CLOSED_POS)
        self._release_open = style.command(style.release_fraction, so.GRIPPER_OPEN_POS,
                                           so.GRIPPER_CLOSED_POS)  # fmt: skip
        self.robot = RobotModel.from_spec(so.SPEC)
        self.render_size = render_size
        self.segmentation = segmentation
        self.planner = MotionPlanner(self.robot, rate=1.0 / sim.model.opt.timestep,
                                     posture=so.HOME_Q, speed_scale=0.08, accel_scale=0.3,
                                     step=0.01)  # fmt: skip
        self.render_seconds = 0.0
        self._reset_state()

    def _reset_state(self) -> None:
        self._frames: list[Frame] = []
        self._actions: list[NDArray[np.float32]] = []
        self._step = 0
        self._q = so.HOME_Q.copy()
        self._grip = self._open

    @property
    def frame(self) -> int:
        """Index of the next frame to be recorded."""
        return len(self._frames)

    def _record(self) -> None:
        sim = self.sim
        sim.forward()
        frame = Frame(state=sim.robot_state(), sim_state=sim.get_state(),
                      cmd_pose=self.robot.fk(self._q), cmd_q=self._q.copy(),
                      gripper=self._grip, drawer_opening=0.0)  # fmt: skip
        if self.render_size is not None:
            self.render_seconds += frame.render_views(sim, CAMERAS, self.render_size,
                                                      segmentation=self.segmentation)
        self._frames.append(frame)
        self._actions.append(np.append(np.rad2deg(self._q), self._grip).astype(np.float32))

    def _execute(self, q: NDArray[np.float64], grip: NDArray[np.float64]) -> None:
        """Leader samples ``q`` (T, 5) rad and ``grip`` (T,) gripper.pos, at the physics rate."""
        n = self.sim.substeps
        extra = (-len(q)) % n
        if extra:
            q = np.vstack([q, np.tile(q[-1], (extra, 1))])
            grip = np.concatenate([grip, np.full(extra, grip[-1])])
        for qi, gi in zip(q, grip, strict=True):
            self._q, self._grip = qi, float(gi)
            if self._step % n == 0:
                self._record()
            self.sim.command(qi, np.zeros(5), self.sim.gripper_command(float(gi)))
            self.sim.step()
            self._step += 1

    def _line(self, pos: NDArray[np.float64], quat: NDArray[np.float64], slow: float = 1.0) -> None:
        motion = self.planner.line(self._q, pos, quat, slow=slow)
        self._execute(motion.q, np.full(len(motion.q), self._grip))

    def _gripper(self, target: float) -> None:
        """Ramp the leader's gripper to ``target`` (gripper.pos), then hold."""
        rate = 1.0 / self.sim.model.opt.timestep
        ramp = np.linspace(self._grip, target, round(GRIP_RAMP_S * rate))
        hold = np.full(round(GRIP_HOLD_S * rate), target)
        grip = np.concatenate([ramp, hold])
        self._execute(JointMotion.hold(self._q, len(grip)).q, grip)

    def _ee(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self.robot.fk(self._q)

    def _retreat(self) -> None:
        here, quat = self._ee()
        if here[2] < LIFT_HEIGHT - 0.01:
            self._line(np.array([here[0], here[1], LIFT_HEIGHT]), quat, slow=0.6)

    def _grasp(self, obj: str) -> int:
        spec = so.object_spec(obj)
        p = self.sim.body_pos(obj)
        obj_yaw = Rotation.from_quat(np.roll(self.sim.data.body(obj).xquat, -1)).as_euler("xyz")[2]
        quat = top_down(grasp_yaw(obj_yaw, spec.shape, float(np.arctan2(p[1], p[0]))))
        half_width = spec.size[0]  # box half-extent along x / cylinder radius
        tcp = p + Rotation.from_quat(quat).apply([half_width + MARGIN, 0.0, 0.0])
        z = max(0.008, 0.6 * spec.half_height)
        self._retreat()
        if self._grip != self._open:  # a person closed the empty gripper after a release
            self._gripper(self._open)
        self._line(np.array([tcp[0], tcp[1], LIFT_HEIGHT]), quat)
        self._line(np.array([tcp[0], tcp[1], z]), quat, slow=0.4)
        st = self.style
        if st.stage_fraction is not None:  # close part way, pause with the arm still
            self._gripper(st.command(st.open_fraction - st.stage_fraction,
                                     so.GRIPPER_OPEN_POS, so.GRIPPER_CLOSED_POS))  # fmt: skip
            self._pause(st.stage_pause_s)
        start = self.frame
        self._gripper(so.GRIPPER_CLOSED_POS)
        return self._follower_stop(start)

    def _pause(self, seconds: float) -> None:
        """Hold the arm and the gripper for ``seconds``."""
        n = round(seconds / self.sim.model.opt.timestep)
        self._execute(JointMotion.hold(self._q, n).q, np.full(n, self._grip))

    def _release(self, obj: str, plate: str) -> int:
        pos, quat = self._ee()
        self._line(np.array([pos[0], pos[1], LIFT_HEIGHT]), quat, slow=0.6)
        self.sim.forward()
        if not self.sim.is_held(obj):
            raise _TaskFailure(f"{obj} is not held after the lift")
        tcp, o = self.sim.ee_pose()[0], self.sim.body_pos(obj)
        below = tcp[2] - (o[2] - so.object_spec(obj).half_height)
        c = self.sim.body_pos(plate)[:2] - (o[:2] - tcp[:2])
        self._line(np.array([c[0], c[1], LIFT_HEIGHT]), quat)
        self._line(np.array([c[0], c[1], 2 * so.PLATE_HALF_HEIGHT + below + 0.004]), quat,
                   slow=0.4)  # fmt: skip
        start = self.frame
        self._gripper(self._release_open)
        opens = self._follower_opens(start)
        if self.style.close_after_release:  # up and away, then the empty gripper closes
            self._retreat()
            self._gripper(so.GRIPPER_CLOSED_POS)
        return opens

    def _follower_stop(self, start: int) -> int:
        """First frame after ``start`` where the follower's gripper has stopped closing."""
        g = np.array([f.state[-1] for f in self._frames[start:]], dtype=float)
        moving = np.abs(np.diff(g)) >= STILL
        first_move = int(np.argmax(moving)) if moving.any() else 0
        rest = np.flatnonzero(~moving[first_move:])
        return start + first_move + (int(rest[0]) if len(rest) else len(moving) - first_move)

    def _follower_opens(self, start: int) -> int:
        """First frame after ``start`` where the follower's gripper has started opening."""
        g = np.array([f.state[-1] for f in self._frames[start:]], dtype=float)
        opening = np.flatnonzero(g - g[0] > 2 * STILL)
        return start + (int(opening[0]) if len(opening) else len(g) - 1)

    def run(self, task: Task, layout: Layout) -> Episode:
        """Reset to ``layout``, execute ``task``, judge it; frames only matter on success."""
        self.sim.reset(layout)
        self._reset_state()
        episode = Episode(task=task, layout=layout, status=DemoStatus.SUCCESS)
        rate = 1.0 / self.sim.model.opt.timestep
        try:
            self._execute(np.tile(self._q, (round(0.3 * rate), 1)),
                          np.full(round(0.3 * rate), self._grip))  # fmt: skip
            for st in task.subtasks:
                start = episode.subtasks[-1].end + 1 if episode.subtasks else 0
                if st.action_type == "grasp":
                    inter, held = self._grasp(st.target), ""
                else:
                    inter, held = self._release(st.obj, st.target), st.obj
                episode.subtasks.append(SubtaskRecord(st, start, self.frame - 1, inter, held))
            n = len(self._frames)
            self._retreat()
            del self._frames[n:], self._actions[n:]
            self.sim.forward()
            for st in task.subtasks:
                if st.action_type == "release" and not self.sim.is_on_plate(st.obj, st.target):
                    raise _TaskFailure(f"{st.obj} is not on {st.target} at the end")
        except MotionError as exc:
            episode.status, episode.reason = DemoStatus.PLANNING_FAILED, str(exc)
            return episode
        except _TaskFailure as exc:
            episode.status, episode.reason = DemoStatus.TASK_FAILED, str(exc)
            return episode
        episode.frames = self._frames
        episode.actions = np.array(self._actions, dtype=np.float32)
        return episode
