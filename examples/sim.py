"""A thin stateful wrapper around the tabletop scene: control, state, cameras, predicates.

The arm is driven by joint position targets with velocity feed-forward (two actuators per
joint, see :mod:`examples.scene`), the gripper by a command in the dataset convention
(-1 open, +1 closed). Physics runs at 500 Hz; the dataset records every
:attr:`TabletopSim.substeps`-th step (20 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from examples import scene
from examples.tasks import Layout
from rrs.core.errors import RainError, choice_error

#: The state a dataset frame stores (``label.sim_state``), as ``mj_getState`` returns it:
#: physics plus controls, mocap bodies (the plates) and warm start, so restoring it
#: reproduces the simulation exactly.
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
CAMERAS: tuple[str, ...] = ("agentview", "wrist")


@dataclass(frozen=True)
class CameraFrame:
    """One camera's render: ``rgb`` (H, W, 3) uint8 and ``instances`` (H, W) uint8 ids."""

    rgb: NDArray[np.uint8]
    instances: NDArray[np.uint8]


def geom_ids(model: mujoco.MjModel, names: tuple[str, ...]) -> frozenset[int]:
    """Ids of the geoms ``names`` that ``model`` has."""
    ids = (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in names)
    return frozenset(i for i in ids if i >= 0)


def _cast_no_shadow(scn: mujoco.MjvScene, geoms: frozenset[int]) -> None:
    """Keep the scene's copies of the model geoms ``geoms`` out of the shadow map (after
    ``update_scene``): MuJoCo's shadow pass skips geoms of the decor category."""
    geom, decor = int(mujoco.mjtObj.mjOBJ_GEOM), int(mujoco.mjtCatBit.mjCAT_DECOR)
    for i in range(scn.ngeom if geoms else 0):
        g = scn.geoms[i]
        if g.objtype == geom and g.objid in geoms:
            g.category = decor


def instance_map(r: mujoco.Renderer, lut: NDArray[np.uint8],
                 skip: frozenset[int] = frozenset()) -> NDArray[np.uint8]:  # fmt: skip
    """Instance ids (H, W) of the scene ``r`` holds (after ``update_scene``).

    MuJoCo's segmentation pass draws each scene geom in the colour of its ``segid + 1``
    (0 where nothing is drawn); a table built from the scene maps those colours to
    ``lut[geom id + 1]``, with ``lut[0]`` for the empty background.

    Args:
        r: A renderer whose scene is up to date (it is rendered again, segmented).
        lut: Model geom id + 1 -> instance id (:func:`examples.scene.instance_lut`).
        skip: Model geoms left out of the pass (their pixels show what lies behind them).
    """
    scn = r.scene
    ids = np.full(scn.ngeom + 1, lut[0], np.uint8)  # segid + 1 -> instance id
    geom = int(mujoco.mjtObj.mjOBJ_GEOM)
    for i in range(scn.ngeom):
        g = scn.geoms[i]
        if g.objtype != geom:
            continue
        if g.objid in skip:
            g.segid = -1  # not drawn
        elif g.segid >= 0:
            ids[g.segid + 1] = lut[g.objid + 1]
    flags = [int(mujoco.mjtRndFlag.mjRND_SEGMENT), int(mujoco.mjtRndFlag.mjRND_IDCOLOR)]
    scn.flags[flags] = 1
    try:
        colour = r.render()
    finally:
        scn.flags[flags] = 0
    if scn.ngeom < 255:  # every segid + 1 fits the red channel
        return ids[colour[..., 0]]
    c = colour.astype(np.uint32)
    return ids[c[..., 0] | (c[..., 1] << 8) | (c[..., 2] << 16)]


class TabletopSim:
    """The scene's physics with a controller interface and success predicates."""

    fps = 20

    def __init__(self, model: mujoco.MjModel | None = None) -> None:
        model = scene.build_model() if model is None else model
        self.model: mujoco.MjModel = model
        self.data = mujoco.MjData(model)
        self.substeps = round(1.0 / (self.fps * model.opt.timestep))
        self._arm_qadr = np.array([model.joint(j).qposadr[0] for j in scene.ARM_JOINTS])
        self._finger_qadr = np.array([model.joint(j).qposadr[0] for j in scene.FINGER_JOINTS])
        self._drawer_qadr = model.joint(scene.DRAWER_JOINT).qposadr[0]
        self._ee_body = model.body(scene.EE_BODY).id
        self._lut = scene.instance_lut(model)
        self._renderers: dict[int, mujoco.Renderer] = {}
        self._shadowless = geom_ids(model, scene.SHADOWLESS_GEOMS)
        self._unsegmented = geom_ids(model, scene.UNSEGMENTED_GEOMS)

    # -- state --------------------------------------------------------------------------
    def reset(self, layout: Layout) -> None:
        """Put the robot at home, the gripper open, the drawer open and objects per ``layout``."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._arm_qadr] = scene.HOME_Q
        d.qpos[self._finger_qadr] = scene.FINGER_OPEN
        d.qpos[self._drawer_qadr] = scene.DRAWER_OPEN
        for name, (x, y, yaw) in layout.objects.items():
            adr = m.joint(f"{name}_free").qposadr[0]
            half = next(o.half_height for o in scene.OBJECTS if o.name == name)
            d.qpos[adr : adr + 3] = (x, y, half + 1e-4)
            d.qpos[adr + 3 : adr + 7] = Rotation.from_euler("z", yaw).as_quat(scalar_first=True)
        for name, (x, y) in layout.plates.items():
            d.mocap_pos[m.body(name).mocapid[0]] = (x, y, 0.0)
        self.command(scene.HOME_Q, np.zeros(7), -1.0)
        mujoco.mj_forward(m, d)

    def get_state(self) -> NDArray[np.float64]:
        """The full physics state (``mj_getState`` with :data:`STATE_SPEC`)."""
        size = mujoco.mj_stateSize(self.model, STATE_SPEC)
        state = np.empty(size, dtype=np.float64)
        mujoco.mj_getState(self.model, self.data, state, STATE_SPEC)
        return state

    def set_state(self, state: NDArray[np.float64]) -> None:
        """Restore a state recorded by :meth:`get_state` (controls are set by the caller)."""
        mujoco.mj_setState(self.model, self.data, np.asarray(state, np.float64), STATE_SPEC)
        mujoco.mj_forward(self.model, self.data)

    # -- control ------------------------------------------------------------------------
    def command(self, q: NDArray[np.float64], qd: NDArray[np.float64], gripper: float) -> None:
        """Set joint targets ``q`` (7,) rad, feed-forward ``qd`` (7,) rad/s, gripper in [-1, 1]."""
        ctrl = self.data.ctrl
        ctrl[0:7], ctrl[7:14] = q, qd
        width = scene.FINGER_OPEN + (scene.FINGER_CLOSED - scene.FINGER_OPEN) * (gripper + 1) / 2
        ctrl[14:16] = width

    def step(self, n: int = 1) -> None:
        """Advance the physics ``n`` steps of ``model.opt.timestep``.

        After ``mj_step`` the derived quantities (body poses, contacts) still describe the
        state *before* the last integration; call :meth:`forward` before observing.
        """
        mujoco.mj_step(self.model, self.data, nstep=n)

    def forward(self) -> None:
        """Recompute poses and contacts from the current state (``mj_forward``)."""
        mujoco.mj_forward(self.model, self.data)

    # -- observations -------------------------------------------------------------------
    @property
    def arm_q(self) -> NDArray[np.float64]:
        """Arm joint positions (7,), rad."""
        return self.data.qpos[self._arm_qadr].copy()

    @property
    def gripper_width(self) -> float:
        """Distance between the fingers (m)."""
        return float(self.data.qpos[self._finger_qadr].sum())

    @property
    def drawer_opening(self) -> float:
        """How far the drawer is pulled out (m); 0 is closed."""
        return float(self.data.qpos[self._drawer_qadr])

    def robot_state(self) -> NDArray[np.float32]:
        """``observation.state``: 7 joint positions (rad) + gripper width (m)."""
        return np.append(self.arm_q, self.gripper_width).astype(np.float32)

    def ee_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """TCP position (3,) m and quaternion (x, y, z, w) in the base (= world) frame."""
        d = self.data
        quat_wxyz = d.xquat[self._ee_body]
        return d.xpos[self._ee_body].copy(), np.roll(quat_wxyz, -1)

    def body_pos(self, name: str) -> NDArray[np.float64]:
        """World position (3,) of a body, m."""
        return self.data.body(name).xpos.copy()

    def _renderer(self, size: int) -> mujoco.Renderer:
        r = self._renderers.get(size)
        if r is None:
            try:
                r = self._renderers[size] = mujoco.Renderer(self.model, size, size)
            except mujoco.FatalError as exc:
                raise RainError(
                    "offscreen rendering failed; on a machine without a display set "
                    "MUJOCO_GL=egl before mujoco is imported (the rrs command does this)"
                ) from exc
        return r

    def render_rgb(self, camera: str, size: int) -> NDArray[np.uint8]:
        """RGB image (size, size, 3) of ``camera``: one render pass."""
        r = self._renderer(size)
        r.update_scene(self.data, camera)
        _cast_no_shadow(r.scene, self._shadowless)
        return np.asarray(r.render())  # a new array each call

    def render(self, camera: str, size: int) -> CameraFrame:
        """RGB and instance-id map of ``camera`` at ``size`` x ``size`` pixels (two passes
        over one scene update)."""
        rgb = self.render_rgb(camera, size)
        instances = instance_map(self._renderer(size), self._lut, self._unsegmented)
        return CameraFrame(rgb=rgb, instances=instances)

    def close(self) -> None:
        """Free the offscreen GL contexts (call before the interpreter exits)."""
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def __enter__(self) -> TabletopSim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- success predicates -------------------------------------------------------------
    def is_held(self, obj: str) -> bool:
        """The object is lifted off the table and touches both fingers."""
        if self.body_pos(obj)[2] < scene.object_spec(obj).half_height + 0.02:
            return False
        touching = self._contact_bodies(obj)
        return {"panda_leftfinger", "panda_rightfinger"} <= touching

    def is_on_plate(self, obj: str, plate: str) -> bool:
        """The object rests on the plate: above it, inside its rim, no finger contact."""
        p, c = self.body_pos(obj), self.body_pos(plate)
        top = 2 * scene.PLATE_HALF_HEIGHT + scene.object_spec(obj).half_height
        inside = np.linalg.norm(p[:2] - c[:2]) < scene.PLATE_RADIUS - 0.01
        return bool(inside and abs(p[2] - top) < 0.01 and not self._finger_contact(obj))

    def is_in_drawer(self, obj: str) -> bool:
        """The object lies on the drawer floor, inside its walls."""
        p = self.body_pos(obj)
        drawer = self.data.body("drawer")
        local = drawer.xmat.reshape(3, 3).T @ (p - drawer.xpos)
        hx, hy = scene.DRAWER_INNER_HALF
        on_floor = abs(p[2] - scene.DRAWER_FLOOR_Z - scene.object_spec(obj).half_height) < 0.015
        return bool(abs(local[0]) < hx and abs(local[1]) < hy and on_floor)

    def is_drawer_closed(self) -> bool:
        """The drawer's opening is below :data:`examples.scene.DRAWER_CLOSED_TOL`."""
        return self.drawer_opening <= scene.DRAWER_CLOSED_TOL

    def subtask_done(self, action_type: str, target: str, obj: str = "") -> bool:
        """Whether the effect of a subtask holds now.

        Args:
            action_type: ``"grasp"`` (``target`` lifted and held), ``"release"`` (``obj``
                rests on the plate or in the drawer ``target``) or ``"close"`` (the drawer
                is closed).
            target: The subtask's target name.
            obj: The object carried, for release.
        """
        if action_type == "grasp":
            return self.is_held(target)
        if action_type == "release":
            return self.is_in_drawer(obj) if target == "drawer" else self.is_on_plate(obj, target)
        if action_type == "close":
            return self.is_drawer_closed()
        raise choice_error("action_type", action_type, ("grasp", "release", "close"))

    def _contact_bodies(self, obj: str) -> set[str]:
        m, d, bid = self.model, self.data, self.model.body(obj).id
        out = set()
        for c in d.contact[: d.ncon]:
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if bid in (b1, b2):
                out.add(m.body(b2 if b1 == bid else b1).name)
        return out

    def _finger_contact(self, obj: str) -> bool:
        return bool(self._contact_bodies(obj) & {"panda_leftfinger", "panda_rightfinger"})
