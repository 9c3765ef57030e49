"""The simulators' instance maps against MuJoCo's own segmentation rendering.

``examples.sim.instance_map`` reads the id colours of MuJoCo's segmentation pass through a
table built per scene; ``mujoco.Renderer``'s segmentation mode (object id and type per
pixel) is the independent reference. Both render on this machine, in this process.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from examples import scene, tasks
from examples.sim import TabletopSim, instance_map


def _geoms(model: mujoco.MjModel, data: mujoco.MjData, camera: str | int,
           size: int) -> np.ndarray:  # fmt: skip
    """The model geom id (H, W) of every pixel (-1: none), by ``mujoco.Renderer``."""
    r = mujoco.Renderer(model, size, size)
    try:
        r.enable_segmentation_rendering()
        r.update_scene(data, camera)
        seg = r.render()
    finally:
        r.close()
    return np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)


@pytest.mark.parametrize("camera", ["agentview", "wrist"])
def test_the_tabletop_maps_equal_mujocos_segmentation(camera: str) -> None:
    with TabletopSim() as sim:
        sim.reset(tasks.sample_layout(np.random.default_rng(3)))
        got = sim.render(camera, 64).instances
        want = scene.instance_lut(sim.model)[_geoms(sim.model, sim.data, camera, 64) + 1]
    # the floor, left out of the pass, has the background's id 0 and nothing beneath it
    assert np.array_equal(got, want)
    assert set(np.unique(want)) - {0}, "the view shows no object: a vacuous comparison"


def _many_boxes(n: int) -> mujoco.MjModel:
    spec = mujoco.MjSpec()
    spec.visual.global_.offwidth = spec.visual.global_.offheight = 64
    for i in range(n):
        x, y = divmod(i, 20)
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02, 0.02, 0.02],
                                pos=[0.05 * x - 0.4, 0.05 * y - 0.5, 0])  # fmt: skip
    spec.worldbody.add_camera(name="top", pos=[0, 0, 1.6])
    return spec.compile()


def test_more_than_254_geoms_use_every_colour_channel() -> None:
    model = _many_boxes(300)  # segid + 1 goes past 255: the green channel carries it
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    lut = np.zeros(model.ngeom + 1, np.uint8)
    lut[1:] = 1 + np.arange(model.ngeom) % 250
    r = mujoco.Renderer(model, 64, 64)
    try:
        r.update_scene(data, "top")
        got = instance_map(r, lut)
        r.update_scene(data, "top")
        skipped = instance_map(r, lut, frozenset({299}))
    finally:
        r.close()
    geoms = _geoms(model, data, "top", 64)
    want = lut[geoms + 1]
    assert np.array_equal(got, want)
    assert len(np.unique(geoms)) > 256
    gone = geoms == 299  # its pixels show the background behind it
    assert gone.any() and (skipped[gone] == 0).all() and np.array_equal(skipped[~gone], want[~gone])
