"""``rrs annotate --robot so101 --boxes ... --registry ...`` on an SO-101 recording as
``lerobot-record`` writes it (degrees, ``shoulder_pan.pos`` names, 0..100 gripper, the
leader as ``action``, no segmentation, no meta/rain). EE poses are checked in metres
against MuJoCo's forward kinematics of the same URDF, at the interaction frames."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from so101_recording import BOXES, LAG, REGISTRY, Recording, write_recording

from dataset_tools.lerobot_io import open_dataset
from rrs.cli import main
from rrs.core.robots import PRESETS, resolve_robot

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Recording:
    return write_recording(tmp_path_factory.mktemp("so101") / "recording")


@pytest.fixture(scope="module")
def annotated(recording: Recording, tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("so101_labelled")
    (d / "registry.yaml").write_text(REGISTRY)
    (d / "boxes.yaml").write_text(BOXES)
    out = d / "labelled"
    argv = ["annotate", str(recording.root), "--out", str(out), "--robot", "so101",
            "--boxes", str(d / "boxes.yaml"), "--registry", str(d / "registry.yaml"),
            "--quiet", "--json", str(d / "summary.json")]  # fmt: skip
    assert main(argv) == 0
    return out


def _mujoco_fk(q_rad: np.ndarray) -> np.ndarray:
    """Position (m) of gripper_frame_link by MuJoCo's kinematics of the SO-101 URDF."""
    import mujoco

    root = ET.parse(PRESETS["so101"].urdf_path()).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler", fusestatic="false")
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    data = mujoco.MjData(model)
    for name, q in zip(PRESETS["so101"].arm_joints, q_rad, strict=True):
        data.qpos[model.joint(name).qposadr[0]] = q
    mujoco.mj_kinematics(model, data)
    return np.array(data.body("gripper_frame_link").xpos)


def test_interactions_on_the_follower_not_the_leader(recording: Recording, annotated: Path) -> None:
    rows = json.loads((annotated / "meta/rain/subtasks.json").read_text())
    assert [(r["action_type"], r["target"]) for r in rows] == [
        ("grasp", "red_cube"), ("release", "plate")]  # fmt: skip
    assert rows[0]["interaction_frame"] == recording.grasp_frame == 36 + LAG + 3
    assert rows[1]["interaction_frame"] == recording.release_frame == 92 + LAG + 4
    # the 0.07 step at frame 15 is no grasp
    assert rows[0]["interaction_frame"] > 15 + 20


def test_ee_pose_at_interactions_matches_mujoco_fk_in_metres(
    recording: Recording, annotated: Path
) -> None:
    ds = open_dataset(annotated)
    ee = np.asarray(ds.hf_dataset.with_format("numpy")["label.ee_pose"])
    for frame in (0, recording.grasp_frame, recording.release_frame, 140):
        expect = _mujoco_fk(np.deg2rad(recording.state[frame, :5].astype(np.float64)))
        err = np.linalg.norm(ee[frame, :3] - expect)
        assert err < 1e-5, f"frame {frame}: label.ee_pose is {err * 100:.2f} cm off"
    # degrees read as radians (the bug) would be decimetres off at the grasp
    wrong = _mujoco_fk(np.clip(recording.state[recording.grasp_frame, :5], -1.6, 1.6))
    assert np.linalg.norm(ee[recording.grasp_frame, :3] - wrong) > 0.1


def test_robot_and_action_space_recorded(annotated: Path) -> None:
    info = json.loads((annotated / "meta/rain/info.json").read_text())
    assert info["robot"] == PRESETS["so101"].to_dict()
    space = info["action_space"]
    assert space["kind"] == "joint_absolute"
    assert (space["gripper_open"], space["gripper_closed"]) == (100.0, 0.0)
    summary = json.loads((annotated.parent / "summary.json").read_text())
    assert summary["robot"] == "so101" and summary["action_space"] == "joint_absolute"


def test_unmatched_joint_names_are_an_error_listing_both_sides(
    recording: Recording, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["annotate", str(recording.root), "--out", str(tmp_path / "o"), "--robot", "panda",
            "--quiet"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "panda_joint1" in err and "shoulder_pan.pos" in err and "observation.state" in err
    assert not (tmp_path / "o").exists()


def test_normalised_range_with_calibration_gives_the_same_poses(
    recording: Recording, annotated: Path, tmp_path: Path
) -> None:
    """The same motion recorded without use_degrees (-100..100) plus lerobot's calibration."""
    motors = [*PRESETS["so101"].arm_joints, "gripper"]
    cal = {m: {"id": i + 1, "drive_mode": int(m == "shoulder_lift"), "homing_offset": 0,
               "range_min": 900 + 10 * i, "range_max": 3100 - 10 * i}
           for i, m in enumerate(motors)}  # fmt: skip
    (tmp_path / "cal.json").write_text(json.dumps(cal))
    spec = resolve_robot("so101", joint_units="range_m100_100",
                         calibration=str(tmp_path / "cal.json"))  # fmt: skip
    deg_per_unit = np.rad2deg(spec.arm_to_rad(np.ones(5)))
    normalised = write_recording(tmp_path / "normalised", arm_scale=deg_per_unit)
    assert np.abs(normalised.state[:, :5]).max() <= 100.0
    out = tmp_path / "labelled"
    base = ["annotate", str(normalised.root), "--out", str(out), "--robot", "so101",
            "--joint-units", "range_m100_100", "--quiet"]  # fmt: skip
    assert main(base) == 2  # refused without the calibration file
    assert main([*base, "--calibration", str(tmp_path / "cal.json")]) == 0
    ee = np.asarray(open_dataset(out).hf_dataset.with_format("numpy")["label.ee_pose"])
    ee_deg = np.asarray(open_dataset(annotated).hf_dataset.with_format("numpy")["label.ee_pose"])
    np.testing.assert_allclose(ee[:, :3], ee_deg[:, :3], atol=1e-5)
    rows = json.loads((out / "meta/rain/subtasks.json").read_text())
    assert [r["interaction_frame"] for r in rows] == [
        recording.grasp_frame,
        recording.release_frame,
    ]
