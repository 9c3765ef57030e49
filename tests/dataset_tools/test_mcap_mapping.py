"""The mapping file: YAML and TOML agree, and mistakes are named."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from mcap_cases import mapping, mapping_dict

from dataset_tools.mapping import load_mapping, mapping_from_dict
from rrs.core.errors import ConfigError

TOML = """
fps = 30
task = "put the block on the plate"
ee_pose = { topic = "/ee_pose" }

[robot]
name = "franka_panda"
urdf = "example-robot-data:panda_description/urdf/panda.urdf"
ee_frame = "panda_hand_tcp"
base_frame = "panda_link0"

[cameras.front]
topic = "/front/image_raw"

[cameras.wrist]
topic = "/wrist/image/compressed"
tolerance_s = 0.04

[joints]
topic = "/joint_states"
names = ["panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5",
         "panda_joint6", "panda_joint7"]

[gripper]
topic = "/joint_states"
joint = "panda_finger_joint1"
scale = 2.0
open = 0.08
closed = 0.0
"""


def test_yaml_and_toml_give_the_same_mapping(tmp_path: Path) -> None:
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(mapping_dict()))
    (tmp_path / "m.toml").write_text(TOML)
    m = load_mapping(tmp_path / "m.yaml")
    assert m == load_mapping(tmp_path / "m.toml") == mapping()
    assert m.reference.name == "front"
    assert m.tolerance(m.cameras[0]) == pytest.approx(1 / 60)
    assert m.tolerance(m.cameras[1]) == 0.04
    assert m.joints.names[0] == "panda_joint1" and m.gripper.scale == 2.0


def test_per_bag_tasks_and_relative_urdf(tmp_path: Path) -> None:
    (tmp_path / "robot.urdf").write_text("<robot name='r'/>")
    d = mapping_dict(tasks={"b.mcap": "open the drawer", "c": "close it"})
    d["robot"] = {**d["robot"], "urdf": "robot.urdf"}
    m = mapping_from_dict(d, base_dir=tmp_path)
    assert m.robot.urdf == str((tmp_path / "robot.urdf").resolve())
    assert [m.task_for(Path(p)) for p in ("x/b.mcap", "c.mcap", "a.mcap")] == [
        "open the drawer", "close it", "put the block on the plate"]  # fmt: skip
    d["robot"] = {**d["robot"], "urdf": "missing.urdf"}
    with pytest.raises(ConfigError, match="missing.urdf does not exist"):
        mapping_from_dict(d, base_dir=tmp_path)


@pytest.mark.parametrize(("change", "match"), [
    ({"fsp": 30}, r"fsp.*choose one of.*'fps'"),
    ({"time_source": "wall"}, "time_source='wall'.*'header', 'log'"),
    ({"reference_camera": "top"}, "reference_camera='top'.*'front', 'wrist'"),
    ({"fps": 0}, "fps=0"),
    ({"joints": {"topic": "/j", "names": ["a", "a"]}}, "unique"),
    ({"joints": {"names": ["a"]}}, "joints.*topic"),
    ({"cameras": {"a": {"topic": "/x"}, "b": {"topic": "/x"}}}, "distinct"),
    ({"cameras": {"a": {"topic": "/x", "encoding": "rgb8"}}}, r"cameras.a.encoding"),
    ({"gripper": {"topic": "/j", "joint": "f", "open": 1.0, "closed": 1.0}}, "must differ"),
])  # fmt: skip
def test_mistakes_are_named(change: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        mapping_from_dict(mapping_dict(**change))


def test_unparsable_files(tmp_path: Path) -> None:
    (tmp_path / "m.toml").write_text("fps = = 3")
    with pytest.raises(ConfigError, match="does not parse"):
        load_mapping(tmp_path / "m.toml")
    (tmp_path / "m.json").write_text("{}")
    with pytest.raises(ConfigError, match="suffix"):
        load_mapping(tmp_path / "m.json")
    with pytest.raises(ConfigError, match="does not exist"):
        load_mapping(tmp_path / "nope.yaml")
