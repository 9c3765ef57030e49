"""The embedded scene: contents, kinematic agreement with pinocchio, instance ids."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from examples import scene
from examples.sim import TabletopSim
from examples.tasks import sample_layout
from rrs.core.robot import RobotModel


@pytest.fixture(scope="module")
def sim() -> TabletopSim:
    s = TabletopSim()
    yield s
    s.close()


def test_scene_contents(sim: TabletopSim) -> None:
    m = sim.model
    free = [m.joint(f"{o.name}_free").type[0] for o in scene.OBJECTS]
    assert len(scene.OBJECTS) >= 3 and all(t == 0 for t in free)  # mjJNT_FREE == 0
    assert len({o.rgba for o in scene.OBJECTS}) == len(scene.OBJECTS)
    assert all(m.body(p).mocapid[0] >= 0 for p in scene.PLATES)
    assert m.joint(scene.DRAWER_JOINT).type[0] == 2  # mjJNT_SLIDE
    names = [m.actuator(i).name for i in range(m.nu)]
    assert [f"pos_{j}" for j in scene.ARM_JOINTS] == names[:7]
    assert [f"vel_{j}" for j in scene.ARM_JOINTS] == names[7:14]
    assert m.body(m.cam_bodyid[m.camera("wrist").id]).name == "panda_hand"
    assert m.cam_bodyid[m.camera("agentview").id] == 0


def test_mujoco_tcp_matches_pinocchio_fk(sim: TabletopSim) -> None:
    """Both simulators read the same URDF: the TCP agrees to numerical precision."""
    robot = RobotModel.panda()
    rng = np.random.default_rng(1)
    lim = robot.limits
    sim.reset(sample_layout(rng))
    for _ in range(5):
        q = rng.uniform(lim.lower, lim.upper)
        sim.data.qpos[sim._arm_qadr] = q
        mujoco.mj_kinematics(sim.model, sim.data)
        pos, quat = sim.ee_pose()
        p_ref, q_ref = robot.fk(q)
        assert np.allclose(pos, p_ref, atol=1e-9)
        assert abs(abs(np.dot(quat, q_ref)) - 1.0) < 1e-9


def test_instance_lut_maps_every_object_geom_to_its_id(sim: TabletopSim) -> None:
    m, lut = sim.model, scene.instance_lut(sim.model)
    for name, iid in scene.INSTANCE_IDS.items():
        if name == "robot":
            continue
        body = m.body(name).id
        geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body]
        assert geoms and all(lut[g + 1] == iid for g in geoms), name
    assert lut[m.geom("table").id + 1] == 0
    assert lut[0] == 0  # "no geom" is background
    finger = [g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name == "panda_leftfinger"]
    assert all(lut[g + 1] == scene.INSTANCE_IDS["robot"] for g in finger)
