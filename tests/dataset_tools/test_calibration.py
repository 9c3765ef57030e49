"""The camera calibration file of ``rrs annotate --cameras``, and which hand cameras the
annotator can mask from 3-D."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from annotators.propagation_stage import plan_propagation
from annotators.seeds import BoxSeed
from dataset_tools.calibration import load_calibration
from rrs.core.errors import ConfigError

INTR = {"width": 64, "height": 48, "fx": 50, "fy": 50.0, "cx": 32, "cy": 24.0}


def _write(tmp_path: Path, data: object) -> Path:
    p = tmp_path / "cameras.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_a_calibration_file_round_trips_as_floats(tmp_path: Path) -> None:
    t = np.eye(4)
    t[:3, 3] = (0.05, 0.0, -0.08)
    data = {"cameras": {"wrist": {**INTR, "mount": "tcp", "T_mount_cam": t.tolist()}},
            "table_z": 0}  # fmt: skip
    cal = load_calibration(_write(tmp_path, data))
    assert cal.table_z == 0.0 and list(cal.cameras) == ["wrist"]
    wrist = cal.cameras["wrist"]
    assert wrist["fx"] == 50.0 and isinstance(wrist["width"], float)
    np.testing.assert_array_equal(wrist["T_mount_cam"], t)


@pytest.mark.parametrize("change, message", [
    ({"fx": -1}, r"cameras.wrist.fx: expected a positive number"),
    ({"mount": ""}, r"cameras.wrist.mount: expected 'base' or the robot's EE frame"),
    ({"T_mount_cam": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
     r"cameras.wrist.T_mount_cam: expected a rigid 4x4"),
    ({"T_mount_cam": [[1, 0, 0]]}, r"T_mount_cam: expected a rigid 4x4"),
    ({"cy": None}, r"cameras.wrist.cy: expected a positive number"),
])  # fmt: skip
def test_bad_camera_entries_name_the_file_the_camera_and_the_key(
    tmp_path: Path, change: dict, message: str
) -> None:
    cam = {**INTR, "mount": "tcp", "T_mount_cam": np.eye(4).tolist(), **change}
    with pytest.raises(ConfigError, match=message) as err:
        load_calibration(_write(tmp_path, {"cameras": {"wrist": cam}}))
    assert "cameras.yaml" in str(err.value)


def test_bad_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="missing"):
        load_calibration(_write(tmp_path, {"cameras": {"wrist": {"fx": 1}}}))
    with pytest.raises(ConfigError, match=r"unknown keys \['table'\]; valid"):
        load_calibration(_write(tmp_path, {"cameras": {}, "table": 0.0}))
    with pytest.raises(ConfigError, match="'cameras' mapping"):
        load_calibration(_write(tmp_path, [1, 2]))
    with pytest.raises(ConfigError, match="does not exist"):
        load_calibration(tmp_path / "none.yaml")


def test_which_hand_cameras_are_propagated_and_why_not() -> None:
    base = {**INTR, "mount": "base", "T_mount_cam": np.eye(4).tolist()}
    hand = {**INTR, "mount": "tcp", "T_mount_cam": np.eye(4).tolist()}
    seeds = [BoxSeed(0, "wrist", 0, "cube", (1, 1, 5, 5)), BoxSeed(0, "front", 0, "cube",
                                                                   (1, 1, 5, 5))]  # fmt: skip
    plans, why = plan_propagation(["wrist", "palm"], {"front": base, "wrist": hand}, ["front"],
                                  seeds, ee_frame="tcp", table_z=0.01)  # fmt: skip
    assert [p.view for p in plans] == ["wrist"] and plans[0].fixed_view == "front"
    assert plans[0].seeds == (seeds[0],) and plans[0].table_z == 0.01
    assert "pose is unknown: give it with --cameras FILE" in why["palm"]
    # the fixed camera must be calibrated too
    _, why = plan_propagation(["wrist"], {"wrist": hand}, ["front"], seeds, ee_frame="tcp")
    assert why["wrist"].startswith("no mask: RGB only (propagating it needs a fixed camera")
    # calibrated on another frame than the EE poses': RGB only, and what to pass
    plans, why = plan_propagation(["wrist"], {"front": base, "wrist": hand}, ["front"], seeds,
                                  ee_frame="hand")  # fmt: skip
    assert not plans
    assert "calibrated on 'tcp', the EE poses are of 'hand'" in why["wrist"]
