"""lerobot's normalised -100..100 joint range, mapped to angles with the robot's calibration.

A lerobot robot recorded without ``use_degrees`` writes arm joints in
``MotorNormMode.RANGE_M100_100``: ``n = ((raw - min) / (max - min)) * 200 - 100`` (negated
when the motor's ``drive_mode`` is 1), ``raw`` the encoder ticks clipped to the calibrated
``[range_min, range_max]``. With ``use_degrees`` the same pose reads
``deg = (raw - (min + max) / 2) * 360 / (resolution - 1)`` (no drive-mode sign). So

    deg = s * n * (max - min) * 360 / (200 * (resolution - 1)),   s = -1 if drive_mode else 1

and URDF rad = deg2rad(deg), lerobot's own convention for the SO-101 URDF. The calibration
file is the JSON lerobot writes at calibration time
(``~/.cache/huggingface/lerobot/calibration/robots/<robot type>/<id>.json``)::

    {"shoulder_pan": {"id": 1, "drive_mode": 0, "homing_offset": -1470,
                      "range_min": 758, "range_max": 3292}, ...}

keyed by motor name = URDF joint name for the SO-101. The encoder resolution is 4096 ticks
(Feetech STS3215, the SO-101's motors).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError

STS3215_RESOLUTION = 4096
_KEYS = ("id", "drive_mode", "homing_offset", "range_min", "range_max")


@dataclass(frozen=True)
class MotorCalibration:
    """One motor's entry of a lerobot calibration file (raw encoder ticks)."""

    id: int
    drive_mode: int
    homing_offset: int
    range_min: int
    range_max: int


def read_calibration(path: str | Path) -> dict[str, MotorCalibration]:
    """The motors of a lerobot calibration JSON, by motor name.

    Raises:
        ConfigError: Missing/unreadable file or a malformed entry (names file and motor).
    """
    p = Path(path).expanduser()
    if not p.is_file():
        raise ConfigError(f"calibration file {p} does not exist")
    try:
        data = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ConfigError(f"calibration file {p} is not valid JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"calibration file {p}: expected {{motor: {{{', '.join(_KEYS)}}}}}")
    out = {}
    for motor, entry in data.items():
        if not isinstance(entry, dict) or any(k not in entry for k in _KEYS):
            raise ConfigError(f"calibration file {p}: motor {motor!r} needs the keys {list(_KEYS)}")
        cal = MotorCalibration(**{k: int(entry[k]) for k in _KEYS})
        if cal.range_max <= cal.range_min:
            raise ConfigError(f"calibration file {p}: motor {motor!r} has range_max <= range_min")
        out[str(motor)] = cal
    return out


def _deg_per_unit(calibration: str | Path, arm_joints: Sequence[str],
                  resolution: int) -> NDArray[np.float64]:  # fmt: skip
    cal = read_calibration(calibration)
    missing = [j for j in arm_joints if j not in cal]
    if missing:
        raise ConfigError(
            f"calibration file {calibration} has no motor(s) {missing}; it has "
            f"{sorted(cal)}; the robot's arm joints are {list(arm_joints)}"
        )
    scale = []
    for j in arm_joints:
        c = cal[j]
        sign = -1.0 if c.drive_mode else 1.0
        scale.append(sign * (c.range_max - c.range_min) * 360.0 / (200.0 * (resolution - 1)))
    return np.asarray(scale)


def normalized_to_rad(
    values: NDArray[Any], calibration: str | Path, arm_joints: Sequence[str], *,
    resolution: int = STS3215_RESOLUTION,
) -> NDArray[np.float64]:  # fmt: skip
    """lerobot -100..100 arm values (..., n_arm) -> URDF radians (..., n_arm).

    ``calibration`` is the lerobot calibration JSON, ``arm_joints`` the motors in order.
    """
    scale = _deg_per_unit(calibration, arm_joints, resolution)
    return np.deg2rad(np.asarray(values, dtype=np.float64) * scale)


def rad_to_normalized(
    q: NDArray[Any], calibration: str | Path, arm_joints: Sequence[str], *,
    resolution: int = STS3215_RESOLUTION,
) -> NDArray[np.float64]:  # fmt: skip
    """URDF radians (..., n_arm) -> lerobot -100..100 arm values (unclipped)."""
    scale = _deg_per_unit(calibration, arm_joints, resolution)
    return np.rad2deg(np.asarray(q, dtype=np.float64)) / scale
