"""The SO-101 tabletop: the example-robot-data ``so101.urdf`` built with ``MjSpec``.

The world frame is the robot base frame (``base_link`` at the origin on the table top,
z = 0). The scene is the Panda tabletop (:mod:`examples.scene`) scaled to a 0.3 m arm:

- three graspable objects on free joints with the Panda scene's names (``red_cube``,
  ``green_cylinder``, ``blue_block``), 2.2-2.4 cm wide so the jaws close nearly parallel,
- two placement regions ``left_plate`` (+y) and ``right_plate`` (-y) as mocap bodies,
- no drawer (the families are ``place_one`` and ``place_two``),
- position actuators on the five arm joints and on the gripper, like hobby servos
  (proportional gain, damping, a torque limit; no gravity compensation), so the follower
  lags its targets by about two frames at 30 fps,
- collision boxes on the jaws (the meshes' convex hulls fill the space between them),
- cameras ``front`` (facing the robot) and ``wrist`` (on ``gripper_link``).

Instance ids are :data:`examples.scene.INSTANCE_IDS` (``robot`` for every arm body).
"""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np

from examples.lowpoly import cluster, read_stl
from examples.scene import INSTANCE_IDS, ObjectSpec, _look_at, set_render_quality
from rrs.core.robots import PRESETS

SPEC = PRESETS["so101"]
ARM_JOINTS: tuple[str, ...] = SPEC.arm_joints
GRIPPER_JOINT = SPEC.gripper_joint
EE_BODY = SPEC.ee_frame
FIXED_JAW_BODY, MOVING_JAW_BODY = "gripper_link", "moving_jaw_so101_v1_link"
#: Gripper joint angle (rad) at lerobot's gripper.pos 0 (closed) and 100 (open): the URDF limits.
GRIPPER_Q_CLOSED, GRIPPER_Q_OPEN = -0.174533, 1.74533
HOME_Q = np.array([0.0, -1.2, 1.0, 1.2, 0.0])  # rad: the arm folded above the table
#: lerobot gripper.pos the demonstrator opens to (the jaws 6 cm apart) and closes to.
GRIPPER_OPEN_POS, GRIPPER_CLOSED_POS = 60.0, 0.0
FPS = 30
TIMESTEP = 1.0 / 600.0  # s: 20 physics steps per frame

OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("red_cube", "box", (0.012, 0.012, 0.012), (0.85, 0.15, 0.12, 1.0), mass=0.02),
    ObjectSpec("green_cylinder", "cylinder", (0.011, 0.016), (0.2, 0.7, 0.25, 1.0), mass=0.02),
    ObjectSpec("blue_block", "box", (0.011, 0.011, 0.018), (0.15, 0.3, 0.85, 1.0), mass=0.02),
)
PLATES: tuple[str, ...] = ("left_plate", "right_plate")
PLATE_RADIUS, PLATE_HALF_HEIGHT = 0.04, 0.004

#: Jaw collision boxes: (body, centre (3,) m and quaternion (w, x, y, z) in the body frame,
#: half-sizes (3,) m). Both lie on the jaws' inner faces over the last 4.2 cm of the jaws,
#: derived from the meshes (moving jaw at 0 rad, where its face is parallel to the fixed one).
JAW_PADS = (
    (FIXED_JAW_BODY, (-0.0124, -0.00022, -0.07713), (0.0, 0.0, 1.0, 0.0), (0.0045, 0.009, 0.021)),
    (MOVING_JAW_BODY, (-0.0066, -0.05373, 0.01902), (0.70711, 0.0, 0.0, -0.70711),
     (0.0045, 0.009, 0.021)),
)  # fmt: skip
MESH_CELL = 0.003  # m: grid of the low-poly meshes
KP, KV, TORQUE = 40.0, 3.0, 3.0  # arm servo: N m/rad, N m s/rad, N m
GRIP_KP, GRIP_KV, GRIP_TORQUE = 4.0, 0.2, 0.4


def object_spec(name: str) -> ObjectSpec:
    """The SO-101 scene's object called ``name``."""
    from rrs.core.errors import ConfigError

    for obj in OBJECTS:
        if obj.name == name:
            return obj
    raise ConfigError(f"unknown object {name!r}; choose one of: {[o.name for o in OBJECTS]}")


def _robot_spec() -> mujoco.MjSpec:
    """The URDF as an MjSpec, each STL mesh replaced by a low-poly copy (inline vertices)."""
    urdf = SPEC.urdf_path()
    meshdir = Path(urdf).parent.parent / "meshes" / "so101"
    compiler = (
        f'<mujoco><compiler meshdir="{meshdir}" strippath="true" discardvisual="true" '
        'fusestatic="false" balanceinertia="true"/></mujoco>'
    )
    text = re.sub(r"(<robot[^>]*>)", r"\1" + compiler, Path(urdf).read_text(), count=1)
    spec = mujoco.MjSpec.from_string(text)
    for mesh in spec.meshes:
        verts, faces = cluster(read_stl(meshdir / Path(mesh.file).name), MESH_CELL)
        mesh.file = ""
        mesh.uservert = verts.reshape(-1).tolist()
        mesh.userface = faces.reshape(-1).tolist()
    return spec


def _configure_robot(spec: mujoco.MjSpec) -> None:
    for jname in ARM_JOINTS:
        j = spec.joint(jname)
        j.armature, j.damping = 0.005, [0.05, 0.0, 0.0]
        act = spec.add_actuator(name=f"pos_{jname}", target=jname)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gainprm[0], act.biasprm[1], act.biasprm[2] = KP, -KP, -KV
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.forcelimited, act.forcerange = True, [-TORQUE, TORQUE]
    g = spec.joint(GRIPPER_JOINT)
    g.armature, g.damping = 0.002, [0.02, 0.0, 0.0]
    act = spec.add_actuator(name=f"pos_{GRIPPER_JOINT}", target=GRIPPER_JOINT)
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.gainprm[0], act.biasprm[1], act.biasprm[2] = GRIP_KP, -GRIP_KP, -GRIP_KV
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    act.forcelimited, act.forcerange = True, [-GRIP_TORQUE, GRIP_TORQUE]
    act.ctrllimited, act.ctrlrange = True, [GRIPPER_Q_CLOSED, GRIPPER_Q_OPEN]
    # base_link is welded to the world, so MuJoCo's parent-child filter skips its child
    spec.add_exclude(bodyname1="base_link", bodyname2="shoulder_link")
    for body in (FIXED_JAW_BODY, MOVING_JAW_BODY):
        for geom in spec.body(body).geoms:
            geom.contype, geom.conaffinity = 0, 0
    for body, pos, quat, half in JAW_PADS:
        spec.body(body).add_geom(
            name=f"{body}_pad", type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(pos), quat=list(quat),
            size=list(half), rgba=[0.2, 0.2, 0.2, 1.0], friction=[1.5, 0.02, 0.002], condim=4,
            solref=[0.01, 1.0], mass=0.001,
        )  # fmt: skip
    spec.body(FIXED_JAW_BODY).add_camera(
        name="wrist", pos=[-0.04, 0.0, -0.035], xyaxes=[0, -1, 0, 0.94, 0, 0.342], fovy=75.0
    )


def _add_world(spec: mujoco.MjSpec) -> None:
    world = spec.worldbody
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = 3
    set_render_quality(spec)
    world.add_light(pos=[0.2, 0.0, 1.0], dir=[0.0, 0.0, -1.0], castshadow=True)
    world.add_light(pos=[0.6, 0.5, 0.8], dir=[-0.6, -0.5, -0.6], castshadow=False,
                    diffuse=[0.4, 0.4, 0.4])  # fmt: skip
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0.15, 0.0, -0.01],
                   size=[0.35, 0.4, 0.01], rgba=[0.62, 0.5, 0.38, 1.0],
                   friction=[1.0, 0.01, 0.001])  # fmt: skip
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, pos=[0, 0, -0.75],
                   size=[3, 3, 0.1], rgba=[0.3, 0.32, 0.35, 1.0])  # fmt: skip
    for obj in OBJECTS:
        body = world.add_body(name=obj.name, pos=[0.2, 0.0, obj.half_height])
        body.add_freejoint(name=f"{obj.name}_free")
        box = obj.shape == "box"
        body.add_geom(name=obj.name,
                      type=mujoco.mjtGeom.mjGEOM_BOX if box else mujoco.mjtGeom.mjGEOM_CYLINDER,
                      size=list(obj.size) + [0] * (3 - len(obj.size)), rgba=list(obj.rgba),
                      mass=obj.mass, friction=[1.5, 0.02, 0.002], condim=4,
                      solref=[0.01, 1.0])  # fmt: skip
    rgba_plate = {"left_plate": [0.92, 0.92, 0.88, 1.0], "right_plate": [0.95, 0.8, 0.3, 1.0]}
    for i, name in enumerate(PLATES):
        body = world.add_body(name=name, mocap=True, pos=[0.2, 0.12 * (1 - 2 * i), 0.0])
        body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                      pos=[0, 0, PLATE_HALF_HEIGHT], size=[PLATE_RADIUS, PLATE_HALF_HEIGHT, 0],
                      rgba=rgba_plate[name])  # fmt: skip
    eye, target = np.array([0.5, 0.0, 0.3]), np.array([0.15, 0.0, 0.04])
    world.add_camera(name="front", pos=eye.tolist(), xyaxes=_look_at(eye, target), fovy=50.0)


def build_spec() -> mujoco.MjSpec:
    """The SO-101 scene as an editable :class:`mujoco.MjSpec`."""
    spec = _robot_spec()
    spec.modelname = "rain_so101_tabletop"
    _configure_robot(spec)
    _add_world(spec)
    return spec


def build_model() -> mujoco.MjModel:
    """Compile the SO-101 scene."""
    return build_spec().compile()


def instance_lut(model: mujoco.MjModel) -> np.ndarray:
    """Lookup table (ngeom + 1,) uint8 from geom id + 1 to instance id (0 background)."""
    lut = np.zeros(model.ngeom + 1, dtype=np.uint8)
    for gid in range(model.ngeom):
        bid = int(model.geom_bodyid[gid])
        while bid != 0:
            name = model.body(bid).name
            if name in INSTANCE_IDS:
                lut[gid + 1] = INSTANCE_IDS[name]
                break
            if int(model.body_parentid[bid]) == 0 and name == "base_link":
                lut[gid + 1] = INSTANCE_IDS["robot"]
                break
            bid = int(model.body_parentid[bid])
    return lut
