"""The camera calibration file (``rrs annotate --cameras FILE``) and its checks.

A recording rarely carries its cameras' poses, yet a camera on the hand can be masked only
when its pose is known (:mod:`annotators.mask_propagation`). The file gives, per camera, the
record :mod:`dataset_tools.cameras` describes, and optionally the table plane::

    cameras:
      front:
        {width: 640, height: 480, fx: 600.0, fy: 600.0, cx: 320.0, cy: 240.0,
         mount: base, T_mount_cam: [[...], [...], [...], [0, 0, 0, 1]]}
      wrist:
        {width: 640, height: 480, fx: 390.0, fy: 390.0, cx: 320.0, cy: 240.0,
         mount: gripper_tcp, T_mount_cam: [...]}   # mount: the robot's EE frame
    table_z: 0.0    # m, base frame; optional (else estimated from the objects)

The file's cameras are used over ``meta/rain``'s and written to the output's.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rrs.core.errors import ConfigError
from rrs.core.yaml_file import read_yaml

INTRINSICS = ("width", "height", "fx", "fy", "cx", "cy")


@dataclass(frozen=True)
class Calibration:
    """Camera name -> calibration record, and the table plane's height (m) if given."""

    cameras: dict[str, dict[str, Any]] = field(default_factory=dict)
    table_z: float | None = None


def check_camera(calib: Any, *, where: str) -> dict[str, Any]:
    """A calibration record with numbers as floats and ``T_mount_cam`` as a 4x4 list.

    Raises:
        ConfigError: A missing or non-numeric intrinsic, a mount that is not a name, or a
            ``T_mount_cam`` that is not a rigid 4x4 transform.
    """
    if not isinstance(calib, dict):
        raise ConfigError(f"{where}: expected a mapping with {list(INTRINSICS)}, mount and "
                          "T_mount_cam")  # fmt: skip
    missing = [k for k in (*INTRINSICS, "mount", "T_mount_cam") if k not in calib]
    if missing:
        raise ConfigError(f"{where}: missing {missing}")
    out = dict(calib)
    for k in INTRINSICS:
        v = calib[k]
        if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) or v <= 0:
            raise ConfigError(f"{where}.{k}: expected a positive number, got {v!r}")
        out[k] = float(v)
    if not isinstance(calib["mount"], str) or not calib["mount"]:
        raise ConfigError(f"{where}.mount: expected 'base' or the robot's EE frame name")
    t = np.asarray(calib["T_mount_cam"], dtype=object)
    try:
        t = t.astype(float)
    except (TypeError, ValueError):
        t = np.zeros(0)
    if t.shape != (4, 4) or not np.allclose(t[3], [0, 0, 0, 1]) or not np.allclose(
            t[:3, :3] @ t[:3, :3].T, np.eye(3), atol=1e-4):  # fmt: skip
        raise ConfigError(f"{where}.T_mount_cam: expected a rigid 4x4 transform (rotation, "
                          "translation in m, last row 0 0 0 1)")  # fmt: skip
    out["T_mount_cam"] = t.tolist()
    return out


def load_calibration(path: str | Path) -> Calibration:
    """Read and check a calibration file (module docstring)."""
    data = read_yaml(path)
    if not isinstance(data, dict) or not isinstance(data.get("cameras"), dict):
        raise ConfigError(f"{path}: expected a mapping with a 'cameras' mapping of camera "
                          "name -> calibration")  # fmt: skip
    unknown = sorted(set(data) - {"cameras", "table_z"})
    if unknown:
        raise ConfigError(f"{path}: unknown keys {unknown}; valid: ['cameras', 'table_z']")
    cams = {str(n): check_camera(c, where=f"{path}: cameras.{n}")
            for n, c in data["cameras"].items()}  # fmt: skip
    z = data.get("table_z")
    if z is not None and (isinstance(z, bool) or not isinstance(z, int | float)):
        raise ConfigError(f"{path}: table_z: expected a height in m, got {z!r}")
    return Calibration(cams, None if z is None else float(z))
