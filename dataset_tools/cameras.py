"""Camera calibration records in ``meta/rain/`` and pinhole projection of 3D labels.

A calibration is a dict (JSON-friendly) with ``width``, ``height``, ``fx``, ``fy``, ``cx``,
``cy`` (pixels), ``mount`` (``"base"`` for a fixed camera, or the name of the robot frame
the camera rides on, e.g. ``"panda_hand_tcp"``) and ``T_mount_cam``: the 4x4 pose of the
camera in the mount frame, in the OpenCV convention (x right, y down, z forward).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core.errors import DatasetError


def pose_matrix(pos: NDArray[np.float64], quat_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    """4x4 homogeneous transform from a position (3,) and quaternion (x, y, z, w)."""
    t = np.eye(4)
    t[:3, :3] = Rotation.from_quat(quat_xyzw).as_matrix()
    t[:3, 3] = pos
    return t


def camera_in_base(calib: dict[str, Any],
                   ee_pose: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
                   ) -> NDArray[np.float64]:  # fmt: skip
    """The camera's 4x4 pose in the base frame (OpenCV axes).

    Args:
        calib: A calibration record.
        ee_pose: EE (position, quaternion xyzw) in the base frame; needed when the camera
            is mounted on the robot.
    """
    t_mount_cam = np.asarray(calib["T_mount_cam"], dtype=float)
    if calib["mount"] == "base":
        return t_mount_cam
    if ee_pose is None:
        raise DatasetError(f"camera mounted on {calib['mount']!r} needs the EE pose to project")
    return pose_matrix(*ee_pose) @ t_mount_cam


def pixel_ray(calib: dict[str, Any], x: float, y: float,
              ee_pose: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # fmt: skip
    """Origin (3,) m and unit direction (3,) in the base frame of the ray through pixel
    (x, y) (pixel units; pixel i spans [i, i + 1), so 0.5 is the first pixel's centre).

    ``ee_pose`` as for :func:`camera_in_base` (a camera on the arm needs it).
    """
    t = camera_in_base(calib, ee_pose)
    d = t[:3, :3] @ np.array(
        [(x - calib["cx"]) / calib["fx"], (y - calib["cy"]) / calib["fy"], 1.0]
    )
    return t[:3, 3].copy(), d / np.linalg.norm(d)


def project(points: NDArray[np.float64], calib: dict[str, Any],
            ee_pose: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
            ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:  # fmt: skip
    """Project base-frame points (N, 3) to pixels (N, 2); returns pixels and in-front flags."""
    t = np.linalg.inv(camera_in_base(calib, ee_pose))
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    cam = pts @ t[:3, :3].T + t[:3, 3]
    z = cam[:, 2]
    front = z > 1e-6
    zs = np.where(front, z, 1.0)
    uv = np.stack([calib["fx"] * cam[:, 0] / zs + calib["cx"],
                   calib["fy"] * cam[:, 1] / zs + calib["cy"]], axis=1)  # fmt: skip
    return uv, front
