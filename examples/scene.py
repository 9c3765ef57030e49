"""The embedded tabletop scene: a Franka Panda (example-robot-data URDF) built with ``MjSpec``.

The world frame is the robot base frame (``panda_link0`` sits at the origin on the table
top, z = 0). Contents:

- three graspable objects on free joints (``red_cube``, ``green_cylinder``, ``blue_block``),
- two placement regions, ``left_plate`` (+y) and ``right_plate`` (-y), as mocap bodies so
  that their per-episode placement is part of MuJoCo's physics state,
- a ``cabinet`` with a sliding ``drawer`` (slide joint ``drawer_slide``, 0 = closed) whose
  opening faces the robot; closing it is the articulated interaction,
- position actuators on the seven arm joints plus velocity actuators that carry the
  velocity feed-forward, gravity compensation on the arm, one position actuator per finger,
- cameras ``agentview`` (third person) and ``wrist`` (on ``panda_hand``).

Every body that the data labels refer to carries an instance id (:data:`INSTANCE_IDS`);
:func:`instance_lut` maps MuJoCo geom ids to them for segmentation maps.
"""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from rrs.core.errors import ConfigError
from rrs.core.robot import panda_urdf_path

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS: tuple[str, ...] = ("panda_finger_joint1", "panda_finger_joint2")
EE_BODY = "panda_hand_tcp"
#: Finger joint target (m, each finger) for an open and a closed gripper.
FINGER_OPEN, FINGER_CLOSED = 0.04, 0.0
DRAWER_JOINT = "drawer_slide"
DRAWER_OPEN = 0.14  # m, how far the drawer starts pulled out
DRAWER_CLOSED_TOL = 0.01  # m, drawer counts as closed below this opening
HOME_Q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])


@dataclass(frozen=True)
class ObjectSpec:
    """A graspable object: ``shape`` is ``"box"`` or ``"cylinder"``; ``size`` half-extents (m)."""

    name: str
    shape: str
    size: tuple[float, ...]
    rgba: tuple[float, float, float, float]
    mass: float = 0.06

    @property
    def half_height(self) -> float:
        """Half of the object's height (m)."""
        return self.size[2] if self.shape == "box" else self.size[1]


OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("red_cube", "box", (0.02, 0.02, 0.02), (0.85, 0.15, 0.12, 1.0)),
    ObjectSpec("green_cylinder", "cylinder", (0.02, 0.028), (0.2, 0.7, 0.25, 1.0)),
    ObjectSpec("blue_block", "box", (0.018, 0.018, 0.03), (0.15, 0.3, 0.85, 1.0)),
)
PLATES: tuple[str, ...] = ("left_plate", "right_plate")


def object_spec(name: str) -> ObjectSpec:
    """The :class:`ObjectSpec` called ``name``; raises listing the scene's objects."""
    for obj in OBJECTS:
        if obj.name == name:
            return obj
    raise ConfigError(f"unknown object {name!r}; choose one of: {[o.name for o in OBJECTS]}")


PLATE_RADIUS, PLATE_HALF_HEIGHT = 0.07, 0.006

#: Cabinet pose (centre of its footprint, m); the drawer slides along -x when opened.
CABINET_POS = (0.70, -0.45)
CABINET_HALF = (0.11, 0.10, 0.065)
DRAWER_INNER_HALF = (0.09, 0.075)  # half-extents of the drawer's floor (x, y), m
#: The closed drawer's front sticks out of the cabinet by this much (m), so a pushing hand
#: clears the cabinet's top edge.
DRAWER_INSET = 0.035
DRAWER_FRONT_THICKNESS = 0.012
DRAWER_FLOOR_Z = 0.016  # world height of the drawer floor's top, m

INSTANCE_IDS: dict[str, int] = {
    "red_cube": 1,
    "green_cylinder": 2,
    "blue_block": 3,
    "left_plate": 4,
    "right_plate": 5,
    "drawer": 6,
    "cabinet": 7,
    "robot": 8,
}


def _robot_spec() -> mujoco.MjSpec:
    """The Panda URDF as an MjSpec, meshes resolved, hand and TCP bodies kept."""
    urdf = panda_urdf_path()
    meshdir = Path(urdf).parent.parent / "meshes" / "collision"
    text = Path(urdf).read_text()
    compiler = (
        f'<mujoco><compiler meshdir="{meshdir}" strippath="true" discardvisual="true" '
        'fusestatic="false" balanceinertia="true"/></mujoco>'
    )
    text = re.sub(r"(<robot[^>]*>)", r"\1" + compiler, text, count=1)
    return mujoco.MjSpec.from_string(text)


def _look_at(eye: np.ndarray, target: np.ndarray) -> list[float]:
    """MuJoCo ``xyaxes`` for a camera at ``eye`` looking at ``target`` (z up)."""
    fwd = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    return [*right, *up]


def _configure_robot(spec: mujoco.MjSpec) -> None:
    kp = [4500, 4500, 3500, 3500, 2000, 2000, 2000]
    kv = [450, 450, 350, 350, 200, 200, 200]
    frc = [87, 87, 87, 87, 12, 12, 12]
    for body in spec.bodies:
        if body.name.startswith("panda_"):
            body.gravcomp = 1.0
    for i, jname in enumerate(ARM_JOINTS):
        spec.joint(jname).armature = 0.1
        spec.joint(jname).damping = [1.0, 0.0, 0.0]
        pos = spec.add_actuator(name=f"pos_{jname}", target=jname)
        pos.trntype = mujoco.mjtTrn.mjTRN_JOINT
        # kp (q* - q) here and kv (qd* - qd) in the velocity actuator below: each force is
        # error-driven, so the per-actuator force limits never clip the feed-forward.
        pos.gainprm[0], pos.biasprm[1] = kp[i], -kp[i]
        pos.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        pos.forcelimited, pos.forcerange = True, [-frc[i], frc[i]]
    for i, jname in enumerate(ARM_JOINTS):
        vel = spec.add_actuator(name=f"vel_{jname}", target=jname)
        vel.trntype = mujoco.mjtTrn.mjTRN_JOINT
        vel.gainprm[0], vel.biasprm[2] = kv[i], -kv[i]
        vel.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        vel.forcelimited, vel.forcerange = True, [-frc[i], frc[i]]
    for jname in FINGER_JOINTS:
        spec.joint(jname).damping = [5.0, 0.0, 0.0]
        act = spec.add_actuator(name=f"pos_{jname}", target=jname)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gainprm[0], act.biasprm[1], act.biasprm[2] = 400.0, -400.0, -10.0
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.forcelimited, act.forcerange = True, [-25.0, 25.0]
        act.ctrllimited, act.ctrlrange = True, [0.0, 0.04]
    for fname in ("panda_leftfinger", "panda_rightfinger"):
        for g in spec.body(fname).geoms:
            g.friction = [1.5, 0.02, 0.002]
            g.condim = 4
            g.solref = [0.01, 1.0]
    hand = spec.body("panda_hand")
    hand.add_camera(
        name="wrist", pos=[0.07, 0.0, 0.02], quat=[0.0, 0.966, 0.0, 0.259], fovy=75.0
    )


#: Offscreen render quality of both scenes: a 512 px shadow map and no multisampling.
#: MuJoCo's renderer runs on the CPU here (EGL, Mesa), where the former 1024 px shadow map
#: with MuJoCo's default 4x multisampling cost 46 ms a Panda frame (both cameras, 128 px)
#: and this 18 ms (``benchmarks/bench_render_options.py`` prints each option's cost). A
#: 256 px map is cheaper still but moves the shadow edges enough that a box-tracked plate
#: was named as the cube beside it (``tests/annotators/test_masks_from_boxes.py``).
SHADOW_MAP_SIZE = 512
MULTISAMPLES = 0
#: World geoms drawn without casting a shadow. The floor lies beneath everything; the
#: table shadows only the floor, which the cameras see as a strip beyond its edges. Left
#: out of the shadow map, they cost 17 % less render CPU a Panda frame (both cameras,
#: 128 px), and the images change only on the floor where the table's shadow fell.
SHADOWLESS_GEOMS: tuple[str, ...] = ("floor", "table")
#: Geoms the segmentation pass does not draw: the floor's instance id is 0, as the empty
#: background's is, and nothing lies beneath it, so the instance maps stay the same.
UNSEGMENTED_GEOMS: tuple[str, ...] = ("floor",)


def set_render_quality(spec: mujoco.MjSpec) -> None:
    """The scenes' shadow map, multisampling and offscreen buffer (640 x 640 at most)."""
    spec.visual.quality.shadowsize = SHADOW_MAP_SIZE
    spec.visual.quality.offsamples = MULTISAMPLES
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 640, 640


def _add_world(spec: mujoco.MjSpec) -> None:
    world = spec.worldbody
    spec.option.timestep = 0.002
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = 3
    set_render_quality(spec)
    world.add_light(pos=[0.6, 0.0, 1.6], dir=[0.0, 0.0, -1.0], castshadow=True)
    world.add_light(pos=[1.2, 0.8, 1.2], dir=[-0.6, -0.5, -0.6], castshadow=False,
                    diffuse=[0.4, 0.4, 0.4])
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0.4, 0.0, -0.02],
                   size=[0.6, 0.7, 0.02], rgba=[0.62, 0.5, 0.38, 1.0], friction=[1.0, 0.01, 0.001])
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, pos=[0, 0, -0.75],
                   size=[3, 3, 0.1], rgba=[0.3, 0.32, 0.35, 1.0])
    for obj in OBJECTS:
        body = world.add_body(name=obj.name, pos=[0.4, 0.0, obj.half_height])
        body.add_freejoint(name=f"{obj.name}_free")
        gtype = mujoco.mjtGeom.mjGEOM_BOX if obj.shape == "box" else mujoco.mjtGeom.mjGEOM_CYLINDER
        body.add_geom(name=obj.name, type=gtype, size=list(obj.size) + [0] * (3 - len(obj.size)),
                      rgba=list(obj.rgba), mass=obj.mass, friction=[1.5, 0.02, 0.002], condim=4,
                      solref=[0.01, 1.0])
    rgba_plate = {"left_plate": [0.92, 0.92, 0.88, 1.0], "right_plate": [0.95, 0.8, 0.3, 1.0]}
    for i, name in enumerate(PLATES):
        body = world.add_body(name=name, mocap=True, pos=[0.45, 0.25 * (1 - 2 * i), 0.0])
        body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[0, 0, PLATE_HALF_HEIGHT],
                      size=[PLATE_RADIUS, PLATE_HALF_HEIGHT, 0], rgba=rgba_plate[name])
    _add_cabinet(world)
    spec.add_exclude(bodyname1="cabinet", bodyname2="drawer")
    eye, target = np.array([1.25, 0.0, 0.75]), np.array([0.45, 0.0, 0.05])
    world.add_camera(name="agentview", pos=eye.tolist(), xyaxes=_look_at(eye, target), fovy=50.0)


def _add_cabinet(world: mujoco.MjsBody) -> None:
    cx, cy = CABINET_POS
    hx, hy, hz = CABINET_HALF
    wall, wood = 0.008, [0.45, 0.3, 0.2, 1.0]
    cab = world.add_body(name="cabinet", pos=[cx, cy, 0.0])
    box = mujoco.mjtGeom.mjGEOM_BOX
    cab.add_geom(name="cabinet_top", type=box, pos=[0, 0, 2 * hz - wall], size=[hx, hy, wall],
                 rgba=wood)
    cab.add_geom(name="cabinet_back", type=box, pos=[hx - wall, 0, hz], size=[wall, hy, hz],
                 rgba=wood)
    for side, sgn in (("left", 1), ("right", -1)):
        cab.add_geom(name=f"cabinet_{side}", type=box, pos=[0, sgn * (hy - wall), hz],
                     size=[hx, wall, hz], rgba=wood)
    dx, dy = DRAWER_INNER_HALF
    dh = 0.035  # half-height of the drawer walls
    drawer = cab.add_body(name="drawer", pos=[-DRAWER_INSET, 0, 0.004])
    drawer.add_joint(name=DRAWER_JOINT, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[-1, 0, 0],
                     range=[0.0, 0.16], damping=[8.0, 0.0, 0.0], frictionloss=0.5, armature=0.05)
    col = [0.8, 0.55, 0.3, 1.0]
    drawer.add_geom(name="drawer_floor", type=box, pos=[0, 0, DRAWER_FLOOR_Z - 0.008],
                    size=[dx, dy, 0.004], rgba=col, mass=0.4)
    drawer.add_geom(name="drawer_front", type=box, pos=[-dx - 0.006, 0, dh + 0.004],
                    size=[0.006, dy + 0.005, dh + 0.004], rgba=col, mass=0.1)
    drawer.add_geom(name="drawer_back", type=box, pos=[dx, 0, dh + 0.008],
                    size=[0.005, dy, dh], rgba=col, mass=0.05)
    for side, sgn in (("left", 1), ("right", -1)):
        drawer.add_geom(name=f"drawer_{side}", type=box, pos=[0, sgn * dy, dh + 0.008],
                        size=[dx, 0.005, dh], rgba=col, mass=0.05)
    drawer.add_geom(name="drawer_handle", type=box, pos=[-dx - 0.02, 0, 0.016],
                    size=[0.008, 0.04, 0.005], rgba=[0.2, 0.2, 0.2, 1.0], mass=0.02)


def drawer_center_x(opening: float) -> float:
    """World x (m) of the drawer floor's centre when pulled out by ``opening`` (m)."""
    return CABINET_POS[0] - DRAWER_INSET - opening


def drawer_front_x(opening: float) -> float:
    """World x (m) of the drawer front's outer face when pulled out by ``opening`` (m)."""
    return drawer_center_x(opening) - DRAWER_INNER_HALF[0] - DRAWER_FRONT_THICKNESS


def build_spec() -> mujoco.MjSpec:
    """The full scene as an editable :class:`mujoco.MjSpec`."""
    spec = _robot_spec()
    spec.modelname = "rain_tabletop"
    _configure_robot(spec)
    _add_world(spec)
    return spec


def build_model() -> mujoco.MjModel:
    """Compile the scene (:func:`export_scene` writes it with its meshes)."""
    return build_spec().compile()


def export_scene(dest: Path, spec: mujoco.MjSpec | None = None) -> str:
    """Write the scene MJCF and its meshes under ``dest`` (``scene.xml`` + ``assets/``).

    The result loads with ``mujoco.MjModel.from_xml_path(dest / "scene.xml")`` without
    example-robot-data installed, so a simulation dataset carries its own scene.

    Args:
        dest: Directory to write into.
        spec: The scene (default: this module's Panda tabletop, :func:`build_spec`).

    Returns:
        The MJCF text written.
    """
    spec = build_spec() if spec is None else spec
    src = Path(spec.meshdir)
    assets = dest / "assets"
    assets.mkdir(parents=True, exist_ok=True)
    for mesh in spec.meshes:
        if not mesh.file:  # vertices given inline: written into the XML
            continue
        name = Path(mesh.file).name
        shutil.copyfile(src / name, assets / name)
    spec.meshdir = "assets"
    spec.modelfiledir = str(dest)  # to_xml() compiles, resolving meshdir against this
    xml = spec.to_xml()
    (dest / "scene.xml").write_text(xml)
    return xml


def instance_lut(model: mujoco.MjModel) -> np.ndarray:
    """Lookup table (ngeom + 1,) uint8 from MuJoCo geom id + 1 to instance id (0 background).

    Index 0 stands for "no geom" (segmentation returns -1 there).
    """
    lut = np.zeros(model.ngeom + 1, dtype=np.uint8)
    for gid in range(model.ngeom):
        bid = int(model.geom_bodyid[gid])
        while bid != 0:
            name = model.body(bid).name
            if name in INSTANCE_IDS:
                lut[gid + 1] = INSTANCE_IDS[name]
                break
            if name.startswith("panda_"):
                lut[gid + 1] = INSTANCE_IDS["robot"]
                break
            bid = int(model.body_parentid[bid])
    return lut
