"""The floor and table cast no shadow: the images may change only on the floor.

``scene.SHADOWLESS_GEOMS`` keeps them out of MuJoCo's shadow map. The floor lies beneath
everything and the table shadows only the floor, so against a plain ``mujoco.Renderer``
(every geom casting) the simulator's image may differ only on floor pixels. Both render on
this machine, in this process.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from examples.demo_rig import get_rig


def _plain(model: mujoco.MjModel, data: mujoco.MjData, camera: str, size: int, *,
           segmentation: bool = False) -> np.ndarray:  # fmt: skip
    r = mujoco.Renderer(model, size, size)
    try:
        if segmentation:
            r.enable_segmentation_rendering()
        r.update_scene(data, camera)
        return r.render()
    finally:
        r.close()


@pytest.mark.parametrize("robot", ["panda", "so101"])
def test_only_floor_pixels_may_change(robot: str) -> None:
    rig = get_rig(robot)
    with rig.new_sim() as sim:
        sim.reset(rig.sample_layout(np.random.default_rng(5)))
        floor = sim.model.geom("floor").id
        for cam in rig.cameras:
            got = sim.render_rgb(cam, 96)
            want = _plain(sim.model, sim.data, cam, 96)
            seg = _plain(sim.model, sim.data, cam, 96, segmentation=True)
            on_floor = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (seg[..., 0] == floor)
            changed = np.any(got != want, axis=-1)
            assert not (changed & ~on_floor).any(), f"{robot} {cam}: a pixel off the floor changed"
