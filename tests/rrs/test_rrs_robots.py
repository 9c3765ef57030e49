"""Robot descriptions: presets, resolve_robot, serialisation, units and name matching."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rrs.core.errors import ConfigError, DatasetError
from rrs.core.joint_names import match_joints
from rrs.core.lerobot_calibration import normalized_to_rad, rad_to_normalized
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS, resolve_robot, spec_from_dict

SO101_NAMES = [f"{j}.pos" for j in PRESETS["so101"].arm_joints] + ["gripper.pos"]


def _urdf_chain_fk(urdf: Path, q: dict[str, float], ee_link: str) -> np.ndarray:
    """EE position by composing the URDF's joint origins and axes (independent of pinocchio)."""
    root = ET.parse(urdf).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain = []
    link = ee_link
    while link in by_child:
        j = by_child[link]
        chain.append(j)
        link = j.find("parent").get("link")
    T = np.eye(4)
    for j in reversed(chain):
        o = j.find("origin")
        xyz = np.array([float(v) for v in o.get("xyz", "0 0 0").split()])
        rpy = [float(v) for v in o.get("rpy", "0 0 0").split()]
        A = np.eye(4)
        A[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
        A[:3, 3] = xyz
        T = T @ A
        if j.get("type") == "revolute":
            axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
            R = np.eye(4)
            R[:3, :3] = Rotation.from_rotvec(axis * q.get(j.get("name"), 0.0)).as_matrix()
            T = T @ R
    return T[:3, 3]


def test_so101_preset_fk_in_degrees_matches_urdf_chain() -> None:
    spec = resolve_robot("so101")
    model = RobotModel.from_spec(spec)
    assert model.joint_names == spec.arm_joints
    deg = np.array([30.0, -45.0, 60.0, 20.0, -90.0])
    q = spec.arm_to_rad(deg)
    np.testing.assert_allclose(q, np.deg2rad(deg))
    pos, _ = model.fk(q)
    expect = _urdf_chain_fk(
        spec.urdf_path(), dict(zip(spec.arm_joints, q, strict=True)), spec.ee_frame
    )
    np.testing.assert_allclose(pos, expect, atol=1e-9)
    # the bug the spec fixes: degrees read as radians put the EE decimetres away
    wrong, _ = model.fk(np.clip(deg, model.limits.lower, model.limits.upper))
    assert np.linalg.norm(wrong - pos) > 0.1


def test_panda_preset_matches_robot_model_panda() -> None:
    spec = resolve_robot("panda")
    assert spec.ee_frame == "panda_hand_tcp" and spec.joint_units == "rad"
    a, b = RobotModel.from_spec(spec), RobotModel.panda()
    q = np.array([0.1, -0.7, 0.2, -2.3, 0.1, 1.5, 0.7])
    np.testing.assert_allclose(a.fk(q)[0], b.fk(q)[0])
    np.testing.assert_allclose(a.limits.acceleration, [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])


def test_unknown_robot_lists_presets() -> None:
    with pytest.raises(ConfigError, match="panda, so101"):
        resolve_robot("ur5")
    with pytest.raises(ConfigError, match="unknown robot option"):
        resolve_robot("so101", ee_link="x")


def test_spec_round_trips_through_meta_rain_entry_and_reads_legacy_entries() -> None:
    spec = resolve_robot("so101", gripper_open=35.0)
    d = json.loads(json.dumps(spec.to_dict()))
    assert spec_from_dict(d) == spec
    legacy = {
        "name": "franka_panda",
        "urdf": PRESETS["panda"].urdf,
        "ee_frame": "panda_hand_tcp",
        "arm_joints": list(PRESETS["panda"].arm_joints),
        "state_gripper": "finger width (m)",
    }
    assert spec_from_dict(legacy) == PRESETS["panda"]
    with pytest.raises(ConfigError, match="unknown keys"):
        spec_from_dict({**d, "bogus": 1})


def test_bare_urdf_orders_joints_and_checks_frames(tmp_path: Path) -> None:
    urdf = str(PRESETS["so101"].urdf_path())
    spec = resolve_robot(
        urdf,
        ee_frame="gripper_frame_link",
        gripper_joint="gripper",
        arm_joints=("wrist_roll", "shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex"),
        joint_features=("e", "a", "b", "c", "d"),
        joint_units="deg",
    )
    assert spec.arm_joints == PRESETS["so101"].arm_joints
    assert spec.joint_features == ("a", "b", "c", "d", "e")
    assert RobotModel.from_spec(spec).nq == 5
    with pytest.raises(ConfigError, match="needs --ee-frame"):
        resolve_robot(urdf)
    with pytest.raises(ConfigError, match="gripper_frame_link"):
        resolve_robot(urdf, ee_frame="tool0")
    with pytest.raises(ConfigError, match="shoulder_pan"):
        resolve_robot(urdf, ee_frame="gripper_frame_link", arm_joints=("shoulder",))
    robot_file = tmp_path / "arm.yaml"
    robot_file.write_text(
        f"name: arm\nurdf: {urdf}\nee_frame: gripper_frame_link\n"
        "gripper_joint: gripper\njoint_units: deg\n"
    )
    from_file = resolve_robot(str(robot_file))
    assert from_file.arm_joints == PRESETS["so101"].arm_joints and from_file.joint_units == "deg"


def test_joints_matched_by_name_never_by_position() -> None:
    spec = PRESETS["so101"]
    names = ["gripper.pos", *reversed(SO101_NAMES[:5])]
    cols = match_joints(spec, names)
    assert cols.arm == (5, 4, 3, 2, 1) and cols.gripper == 0
    values = np.arange(12.0).reshape(2, 6)
    np.testing.assert_array_equal(cols.arm_values(values)[0], [5, 4, 3, 2, 1])
    bare = resolve_robot(
        str(spec.urdf_path()), ee_frame="gripper_frame_link", gripper_joint="gripper"
    )
    assert match_joints(bare, SO101_NAMES).arm == (0, 1, 2, 3, 4)  # j -> "j.pos"
    with pytest.raises(DatasetError, match=r"wrist_roll\.pos.*joint_0"):
        match_joints(spec, [f"joint_{i}" for i in range(6)])
    with pytest.raises(DatasetError, match="no component names"):
        match_joints(spec, None)


def test_gripper_fraction_is_relative_to_open_closed_range() -> None:
    so = PRESETS["so101"]
    np.testing.assert_allclose(so.gripper_fraction([100.0, 50.0, 0.0]), [0.0, 0.5, 1.0])
    np.testing.assert_allclose(PRESETS["panda"].gripper_fraction([0.08, 0.0]), [0.0, 1.0])


def test_normalized_range_needs_calibration_and_round_trips(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="calibration"):
        resolve_robot("so101", joint_units="range_m100_100")
    motors = [*PRESETS["so101"].arm_joints, "gripper"]
    cal = {
        j: {
            "id": i + 1,
            "drive_mode": int(j == "elbow_flex"),
            "homing_offset": 0,
            "range_min": 1000,
            "range_max": 3048,
        }
        for i, j in enumerate(motors)
    }
    path = tmp_path / "so101.json"
    path.write_text(json.dumps(cal))
    spec = resolve_robot("so101", joint_units="range_m100_100", calibration=str(path))
    # n = 100 is raw = range_max, (3048 - 2024) ticks from the middle = 1024 * 360 / 4095 deg
    q = spec.arm_to_rad(np.array([100.0, 0.0, 100.0, -50.0, 10.0]))
    deg100 = 1024 * 360 / 4095
    np.testing.assert_allclose(np.rad2deg(q), [deg100, 0.0, -deg100, -deg100 / 2, deg100 / 10])
    np.testing.assert_allclose(
        rad_to_normalized(normalized_to_rad([[1.0] * 5], path, spec.arm_joints), path,
                          spec.arm_joints),
        [[1.0] * 5],
    )
    del cal["wrist_roll"]
    path.write_text(json.dumps(cal))
    with pytest.raises(ConfigError, match="wrist_roll"):
        spec.arm_to_rad(np.zeros(5))


def test_entry_with_joints_out_of_order_keeps_per_joint_accelerations() -> None:
    panda = PRESETS["panda"]
    shuffled = [panda.arm_joints[i] for i in (1, 0, 2, 3, 4, 5, 6)]
    entry = {"name": "franka_panda", "urdf": panda.urdf, "ee_frame": panda.ee_frame,
             "arm_joints": shuffled, "gripper_feature": "gripper"}  # fmt: skip
    spec = spec_from_dict(entry)
    assert spec.arm_joints == panda.arm_joints and spec.acceleration == panda.acceleration
    cols = match_joints(spec, [*shuffled, "gripper"])
    assert cols.arm == (1, 0, 2, 3, 4, 5, 6) and cols.gripper == 7


def test_robot_options_build_the_spec_and_need_robot() -> None:
    from rrs.cli import build_parser
    from rrs.cli.robot_options import robot_from_args

    parse = build_parser().parse_args
    args = parse(["annotate", "src", "--out", "o", "--robot", "so101", "--gripper-open", "40"])
    spec = robot_from_args(args)
    assert spec == resolve_robot("so101", gripper_open=40.0)
    assert robot_from_args(parse(["augment", "src"])) is None
    with pytest.raises(ConfigError, match="--ee-frame need --robot"):
        robot_from_args(parse(["augment", "src", "--ee-frame", "tool0"]))
