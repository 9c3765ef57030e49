"""Calibration of the scene's cameras, in the format of :mod:`dataset_tools.cameras`."""

from __future__ import annotations

from typing import Any

import numpy as np

from examples import scene
from examples.sim import CAMERAS, TabletopSim

#: MuJoCo cameras look along -z with y up; OpenCV looks along +z with y down.
_MJ_TO_CV = np.diag([1.0, -1.0, -1.0])


def camera_calibration(sim: TabletopSim, resolution: int,
                       cameras: tuple[str, ...] = CAMERAS,
                       ee_body: str = scene.EE_BODY) -> dict[str, dict[str, Any]]:  # fmt: skip
    """Intrinsics and extrinsics of ``cameras`` for square ``resolution`` images; a camera
    on the arm is given relative to ``ee_body`` (the EE frame)."""
    m, d = sim.model, sim.data
    tcp = np.eye(4)
    tcp[:3, :3] = d.xmat[m.body(ee_body).id].reshape(3, 3)
    tcp[:3, 3] = d.xpos[m.body(ee_body).id]
    out: dict[str, dict[str, Any]] = {}
    for cam in cameras:
        cid = m.camera(cam).id
        f = 0.5 * resolution / np.tan(np.deg2rad(m.cam_fovy[cid]) / 2)
        t_world_cam = np.eye(4)
        t_world_cam[:3, :3] = d.cam_xmat[cid].reshape(3, 3) @ _MJ_TO_CV
        t_world_cam[:3, 3] = d.cam_xpos[cid]
        mounted = m.cam_bodyid[cid] != 0
        t = np.linalg.inv(tcp) @ t_world_cam if mounted else t_world_cam
        out[cam] = {"width": resolution, "height": resolution, "fx": f, "fy": f,
                    "cx": resolution / 2, "cy": resolution / 2,
                    "mount": ee_body if mounted else "base",
                    "T_mount_cam": np.round(t, 9).tolist()}  # fmt: skip
    return out
