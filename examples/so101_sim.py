"""The SO-101 tabletop's physics: the :class:`examples.sim.TabletopSim` interface on
:mod:`examples.so101_scene`.

Control is the same as the Panda scene's (joint targets in rad, a gripper command from -1
open to +1 closed); the velocity feed-forward is ignored, since hobby servos take position
targets only. The gripper command maps linearly onto the gripper joint's range
(:data:`examples.so101_scene.GRIPPER_Q_OPEN` .. ``GRIPPER_Q_CLOSED``), as lerobot's
``gripper.pos`` 100 .. 0 does. Physics runs at 600 Hz, the dataset at 30 Hz.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from examples import so101_scene as so
from examples.scene import SHADOWLESS_GEOMS, UNSEGMENTED_GEOMS
from examples.sim import TabletopSim, geom_ids
from examples.tasks import Layout
from rrs.core.errors import choice_error

CAMERAS: tuple[str, ...] = ("front", "wrist")
JAW_BODIES = frozenset({so.FIXED_JAW_BODY, so.MOVING_JAW_BODY})


def gripper_pos(q: float | NDArray[np.float64]) -> NDArray[np.float64]:
    """Gripper joint angle (rad) -> lerobot ``gripper.pos`` (0 closed .. 100 open)."""
    return 100.0 * (np.asarray(q) - so.GRIPPER_Q_CLOSED) / (so.GRIPPER_Q_OPEN - so.GRIPPER_Q_CLOSED)


def gripper_q(pos: float | NDArray[np.float64]) -> NDArray[np.float64]:
    """lerobot ``gripper.pos`` -> gripper joint angle (rad) (inverse of :func:`gripper_pos`)."""
    return so.GRIPPER_Q_CLOSED + np.asarray(pos) / 100.0 * (so.GRIPPER_Q_OPEN - so.GRIPPER_Q_CLOSED)


class So101Sim(TabletopSim):
    """The SO-101 scene with the tabletop simulator's interface and success predicates."""

    fps = so.FPS

    def __init__(self, model: mujoco.MjModel | None = None) -> None:  # noqa: D107
        model = so.build_model() if model is None else model
        self.model = model
        self.data = mujoco.MjData(model)
        self.substeps = round(1.0 / (self.fps * model.opt.timestep))
        self._arm_qadr = np.array([model.joint(j).qposadr[0] for j in so.ARM_JOINTS])
        self._grip_qadr = model.joint(so.GRIPPER_JOINT).qposadr[0]
        self._ee_body = model.body(so.EE_BODY).id
        self._lut = so.instance_lut(model)
        self._renderers: dict[int, mujoco.Renderer] = {}
        self._shadowless = geom_ids(model, SHADOWLESS_GEOMS)
        self._unsegmented = geom_ids(model, UNSEGMENTED_GEOMS)

    def reset(self, layout: Layout) -> None:
        """Robot at home, gripper open, objects and plates per ``layout``."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._arm_qadr] = so.HOME_Q
        d.qpos[self._grip_qadr] = float(gripper_q(so.GRIPPER_OPEN_POS))
        for name, (x, y, yaw) in layout.objects.items():
            adr = m.joint(f"{name}_free").qposadr[0]
            d.qpos[adr : adr + 3] = (x, y, so.object_spec(name).half_height + 1e-4)
            d.qpos[adr + 3 : adr + 7] = Rotation.from_euler("z", yaw).as_quat(scalar_first=True)
        for name, (x, y) in layout.plates.items():
            d.mocap_pos[m.body(name).mocapid[0]] = (x, y, 0.0)
        self.command(so.HOME_Q, np.zeros(5), self.gripper_command(so.GRIPPER_OPEN_POS))
        mujoco.mj_forward(m, d)

    @staticmethod
    def gripper_command(pos: float) -> float:
        """lerobot ``gripper.pos`` -> the -1 (open, 100) .. +1 (closed, 0) command."""
        return float(1.0 - pos / 50.0)

    def command(self, q: NDArray[np.float64], qd: NDArray[np.float64], gripper: float) -> None:
        """Arm targets ``q`` (5,) rad (``qd`` ignored), gripper command in [-1, 1]."""
        self.data.ctrl[0:5] = q
        self.data.ctrl[5] = float(gripper_q(50.0 * (1.0 - np.clip(gripper, -1.0, 1.0))))

    @property
    def arm_command(self) -> NDArray[np.float64]:
        """The arm servos' current targets (5,), rad (part of a restored state)."""
        return self.data.ctrl[0:5].copy()

    @property
    def gripper_width(self) -> float:
        """lerobot ``gripper.pos`` of the follower (0 closed .. 100 open)."""
        return float(gripper_pos(self.data.qpos[self._grip_qadr]))

    @property
    def drawer_opening(self) -> float:
        """The SO-101 scene has no drawer: always 0.0."""
        return 0.0

    def robot_state(self) -> NDArray[np.float32]:
        """``observation.state`` as lerobot records an SO-101: 5 joints (deg), gripper.pos."""
        return np.append(np.rad2deg(self.arm_q), self.gripper_width).astype(np.float32)

    def is_held(self, obj: str) -> bool:
        """The object is lifted off the table (1.5 cm) and touches both jaws."""
        if self.body_pos(obj)[2] < so.object_spec(obj).half_height + 0.015:
            return False
        return self._contact_bodies(obj) >= JAW_BODIES

    def is_on_plate(self, obj: str, plate: str) -> bool:
        """The object rests on the plate: above it, inside its rim, no jaw contact."""
        p, c = self.body_pos(obj), self.body_pos(plate)
        top = 2 * so.PLATE_HALF_HEIGHT + so.object_spec(obj).half_height
        inside = np.linalg.norm(p[:2] - c[:2]) < so.PLATE_RADIUS - 0.005
        touching = bool(self._contact_bodies(obj) & JAW_BODIES)
        return bool(inside and abs(p[2] - top) < 0.006 and not touching)

    def subtask_done(self, action_type: str, target: str, obj: str = "") -> bool:
        """grasp: ``target`` lifted and held; release: ``obj`` on the plate ``target``."""
        if action_type == "grasp":
            return self.is_held(target)
        if action_type == "release":
            return self.is_on_plate(obj, target)
        raise choice_error("action_type", action_type, ("grasp", "release"))
