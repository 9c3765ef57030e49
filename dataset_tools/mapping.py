"""The mapping file of ``rrs import-mcap``: which topics become which dataset features.

YAML (``.yaml``/``.yml``) or TOML (``.toml``), same keys. Example (YAML)::

    fps: 30                      # dataset rate, Hz; frames follow the reference camera
    tolerance_s: 0.015           # image match tolerance, s (default half a period)
    time_source: header          # header.stamp (default) or the bag's log time ("log")
    task: "put the cube in the bowl"
    tasks: {run2.mcap: "open the drawer"}   # per bag (file name or stem)
    robot: {name: franka_panda, urdf: "example-robot-data:panda_description/urdf/panda.urdf",
            ee_frame: panda_hand_tcp, base_frame: panda_link0}
    cameras:                     # in order; the first is the reference unless named
      front: {topic: /front/image_raw}                 # sensor_msgs/Image
      wrist: {topic: /wrist/image/compressed, tolerance_s: 0.034, size: [240, 320]}
    reference_camera: front
    joints: {topic: /joint_states, names: [panda_joint1, panda_joint2, ...], max_gap_s: 0.1}
    gripper: {topic: /joint_states, joint: panda_finger_joint1, scale: 2.0,
              open: 0.08, closed: 0.0}  # state = scale * position; open/closed after scale
    ee_pose: {topic: /ee_pose}   # optional geometry_msgs/PoseStamped
    markers: {topic: /episode, start: start, stop: stop}  # optional std_msgs/String

A marker ``start`` (or ``start:<task>``) opens an episode and ``stop`` closes it; without
markers one bag is one episode.
"""

from __future__ import annotations

import json
import re
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from rrs.core.errors import ConfigError, choice_error
from rrs.core.yaml_file import read_yaml

TIME_SOURCES = ("header", "log")


@dataclass(frozen=True)
class CameraMap:
    """One camera: ``observation.images.<name>`` from an Image or CompressedImage topic."""

    name: str
    topic: str
    tolerance_s: float | None = None
    size: tuple[int, int] | None = None  # (height, width) to resize to, pixels
    calibration: dict[str, Any] | None = None  # written to meta/rain cameras as given


@dataclass(frozen=True)
class JointsMap:
    """Arm joints, selected and ordered by name, from a JointState topic."""

    topic: str
    names: tuple[str, ...]
    max_gap_s: float = 0.1  # widest stretch without a message that is interpolated, s


@dataclass(frozen=True)
class GripperMap:
    """Gripper value = ``scale`` * the position of ``joint`` on a JointState topic."""

    topic: str
    joint: str
    open: float
    closed: float
    scale: float = 1.0


@dataclass(frozen=True)
class PoseMap:
    """EE pose from a PoseStamped topic (stored as ``observation.ee_pose``)."""

    topic: str


@dataclass(frozen=True)
class MarkerMap:
    """Episode markers on a std_msgs/String topic."""

    topic: str
    start: str = "start"
    stop: str = "stop"


@dataclass(frozen=True)
class RobotMap:
    """The robot description written to ``meta/rain``."""

    name: str
    urdf: str
    ee_frame: str
    base_frame: str = ""


@dataclass(frozen=True)
class McapMapping:
    """A parsed, validated mapping file (see the module docstring for the keys)."""

    cameras: tuple[CameraMap, ...]
    joints: JointsMap
    gripper: GripperMap
    robot: RobotMap
    fps: int = 30
    tolerance_s: float | None = None
    reference_camera: str = ""
    time_source: str = "header"
    task: str = ""
    tasks: dict[str, str] = field(default_factory=dict)
    ee_pose: PoseMap | None = None
    markers: MarkerMap | None = None

    def __post_init__(self) -> None:
        if not self.cameras:
            raise ConfigError("mapping: at least one camera is needed")
        if not 1 <= self.fps <= 1000:
            raise ConfigError(f"mapping: fps={self.fps} must be in 1..1000 Hz")
        if self.time_source not in TIME_SOURCES:
            raise choice_error("time_source", self.time_source, TIME_SOURCES)
        names = [c.name for c in self.cameras]
        topics = [c.topic for c in self.cameras]
        if len(set(topics)) != len(topics) or len(set(names)) != len(names):
            raise ConfigError(f"mapping: cameras need distinct names and topics, got {topics}")
        if self.reference_camera and self.reference_camera not in names:
            raise choice_error("reference_camera", self.reference_camera, names)
        for tol in [self.tolerance_s, *(c.tolerance_s for c in self.cameras)]:
            if tol is not None and not 0 < tol < 1:
                raise ConfigError(f"mapping: tolerance_s={tol} must be in (0, 1) s")
        if not self.joints.names or len(set(self.joints.names)) != len(self.joints.names):
            raise ConfigError(f"mapping: joints.names {self.joints.names} must be unique, >= 1")
        if self.joints.max_gap_s <= 0 or self.gripper.scale == 0:
            raise ConfigError("mapping: joints.max_gap_s must be > 0 and gripper.scale != 0")
        if self.gripper.open == self.gripper.closed:
            raise ConfigError("mapping: gripper.open and gripper.closed must differ")

    @property
    def reference(self) -> CameraMap:
        """The camera the frames follow."""
        name = self.reference_camera or self.cameras[0].name
        return next(c for c in self.cameras if c.name == name)

    def tolerance(self, camera: CameraMap) -> float:
        """Image match tolerance of ``camera``, s."""
        return camera.tolerance_s or self.tolerance_s or 0.5 / self.fps

    def task_for(self, bag: Path) -> str:
        """Task string of ``bag``: per-bag entry (name or stem), else the default task."""
        return self.tasks.get(bag.name, self.tasks.get(bag.stem, self.task))

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (recorded in ``meta/rain``)."""
        from dataclasses import asdict

        return json.loads(json.dumps(asdict(self)))


def _build(cls: type, data: Any, where: str, **extra: Any) -> Any:
    if not isinstance(data, dict):
        raise ConfigError(f"mapping: {where} must be a table/mapping, got {type(data).__name__}")
    valid = [f.name for f in fields(cls) if f.name not in extra]
    for key in data:
        if key not in valid:
            raise choice_error(f"mapping key {where}.{key}", key, valid)
    try:
        return cls(**data, **extra)
    except TypeError as exc:  # a missing required key
        raise ConfigError(f"mapping: {where}: {exc}") from exc


def mapping_from_dict(data: dict[str, Any], *, base_dir: Path | None = None) -> McapMapping:
    """Validate a parsed mapping; relative URDF paths resolve against ``base_dir``."""
    d = dict(data)
    if not isinstance(d.get("cameras"), dict):
        raise ConfigError("mapping: 'cameras' must map camera names to {topic: ...}")
    cams = []
    for name, c in d.pop("cameras").items():
        cam = _build(CameraMap, c, f"cameras.{name}", name=str(name))
        if cam.size is not None:
            cam = CameraMap(**{**cam.__dict__, "size": tuple(int(v) for v in cam.size)})
        cams.append(cam)
    subs = {"joints": JointsMap, "gripper": GripperMap, "robot": RobotMap,
            "ee_pose": PoseMap, "markers": MarkerMap}  # fmt: skip
    raw = {k: d.pop(k, None) for k in subs}  # optional sections may be null
    parts: dict[str, Any] = {k: _build(subs[k], v, k) for k, v in raw.items() if v is not None}
    if "joints" in parts:
        parts["joints"] = JointsMap(**{**parts["joints"].__dict__,
                                       "names": tuple(parts["joints"].names)})  # fmt: skip
    if "robot" in parts:
        parts["robot"] = RobotMap(
            **{**parts["robot"].__dict__, "urdf": _resolve_urdf(parts["robot"].urdf, base_dir)}
        )
    return _build(McapMapping, d, "(top level)", cameras=tuple(cams), **parts)


def _resolve_urdf(urdf: str, base_dir: Path | None) -> str:
    """Keep ``package:relative/path`` references; make file paths absolute and check them."""
    if re.match(r"^[A-Za-z][\w.-]+:(?!//)", urdf):
        return urdf
    path = Path(urdf) if base_dir is None else (base_dir / urdf)
    if not path.is_file():
        raise ConfigError(f"mapping: robot.urdf {path} does not exist")
    return str(path.resolve())


def load_mapping(path: str | Path) -> McapMapping:
    """Read a YAML or TOML mapping file.

    Raises:
        ConfigError: the file is missing, not YAML/TOML, malformed, or fails validation.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"mapping file {path} does not exist")
    if path.suffix in (".yaml", ".yml"):
        data = read_yaml(path)
    elif path.suffix == ".toml":
        try:
            data = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"mapping file {path} does not parse: {exc}") from exc
    else:
        raise choice_error("mapping file suffix", path.suffix, (".yaml", ".yml", ".toml"))
    if not isinstance(data, dict):
        raise ConfigError(f"mapping file {path}: the top level must be a mapping")
    return mapping_from_dict(data, base_dir=path.parent)
