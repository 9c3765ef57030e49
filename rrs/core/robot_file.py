"""Robot descriptions from a bare URDF or a small robot file (JSON/YAML).

:func:`spec_from_urdf` builds a :class:`rrs.core.robot_spec.RobotSpec` from a URDF and the options a
user gives (``--ee-frame``, ``--joints``, gripper options); it reads the URDF's joints and
links with the standard library, so a mistyped joint or frame is an error listing what the
URDF has. :func:`load_robot_file` reads a file with the spec's fields, e.g.::

    name: my_arm
    urdf: my_arm.urdf            # relative to the robot file
    ee_frame: tool0
    arm_joints: [j1, j2, j3, j4, j5, j6]
    joint_features: [j1.pos, j2.pos, j3.pos, j4.pos, j5.pos, j6.pos]
    joint_units: deg
    gripper_joint: finger
    gripper_feature: gripper.pos
    gripper_open: 100
    gripper_closed: 0
"""

from __future__ import annotations

import dataclasses
import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from rrs.core.errors import ConfigError
from rrs.core.robot_presets import PRESETS, ROBOT_ALIASES, override
from rrs.core.robot_spec import RobotSpec
from rrs.core.urdf_paths import ERD_PREFIX, resolve_urdf
from rrs.core.yaml_file import parse_yaml

_MOVABLE = ("revolute", "continuous", "prismatic")


@dataclasses.dataclass(frozen=True)
class UrdfTree:
    """Joints and frames of a URDF.

    Attributes:
        movable: Movable joint names in depth-first chain order from the root link.
        frames: Every link and joint name (pinocchio makes a frame of each).
    """

    movable: tuple[str, ...]
    frames: frozenset[str]


def read_urdf_tree(path: Path) -> UrdfTree:
    """Movable joints (chain order) and frame names of the URDF at ``path``.

    Raises:
        ConfigError: The file is not a URDF (names the file).
    """
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ConfigError(f"{path} is not a valid URDF: {exc}") from exc
    if root.tag != "robot":
        raise ConfigError(f"{path} is not a URDF (root element <{root.tag}>, expected <robot>)")
    links = [ln.get("name", "") for ln in root.findall("link")]
    children: dict[str, list[tuple[str, str, str]]] = {}
    child_links = set()
    for j in root.findall("joint"):
        p_el, c_el = j.find("parent"), j.find("child")
        if p_el is None or c_el is None:
            continue
        p, c = p_el.get("link", ""), c_el.get("link", "")
        children.setdefault(p, []).append((j.get("name", ""), j.get("type", ""), c))
        child_links.add(c)
    movable: list[str] = []
    stack = [ln for ln in links if ln not in child_links][::-1]
    while stack:
        link = stack.pop()
        for name, kind, _child in children.get(link, []):
            if kind in _MOVABLE:
                movable.append(name)
        stack.extend(c for _, _, c in reversed(children.get(link, [])))
    joints = [j.get("name", "") for j in root.findall("joint")]
    return UrdfTree(movable=tuple(movable), frames=frozenset(links + joints))


def in_chain_order(spec: RobotSpec) -> RobotSpec:
    """``spec`` with its arm joints (and their features, accelerations) in the URDF's chain
    order; unchanged when they already are or a joint is not in the URDF (reported later,
    when the model is built)."""
    movable = read_urdf_tree(spec.urdf_path()).movable
    if any(j not in movable for j in spec.arm_joints):
        return spec
    order = sorted(range(spec.n_arm), key=lambda i: movable.index(spec.arm_joints[i]))
    if order == list(range(spec.n_arm)):
        return spec
    acc = tuple(spec.acceleration[i] for i in order) if spec.acceleration else ()
    return dataclasses.replace(
        spec,
        arm_joints=tuple(spec.arm_joints[i] for i in order),
        joint_features=tuple(spec.joint_features[i] for i in order),
        acceleration=acc,
    )


def spec_from_urdf(urdf: str, **fields: Any) -> RobotSpec:
    """A :class:`RobotSpec` for a bare URDF plus the given fields.

    ``ee_frame`` is required. ``arm_joints`` default to the URDF's movable joints except
    ``gripper_joint``; given ones are put in chain order (``joint_features`` permuted with
    them; default: the joint names themselves). ``name`` defaults to the URDF's stem.

    Raises:
        ConfigError: No EE frame, or a frame/joint the URDF lacks (both sides listed).
    """
    path = resolve_urdf(urdf)
    tree = read_urdf_tree(path)
    ee = fields.get("ee_frame")
    if not ee:
        raise ConfigError(f"--robot {urdf}: a bare URDF needs --ee-frame NAME (a link or joint)")
    if ee not in tree.frames:
        raise ConfigError(
            f"EE frame {ee!r} is not in {path}; its links/joints: {sorted(tree.frames)}"
        )
    grip = fields.get("gripper_joint", "")
    if grip and grip not in tree.movable:
        raise ConfigError(
            f"gripper joint {grip!r} is not a movable joint of {path}: {list(tree.movable)}"
        )
    given = tuple(fields.get("arm_joints") or (j for j in tree.movable if j != grip))
    unknown = [j for j in given if j not in tree.movable]
    if unknown:
        raise ConfigError(
            f"joints {unknown} are not movable joints of {path}; its movable joints: "
            f"{list(tree.movable)}"
        )
    feats = tuple(fields.get("joint_features") or given)
    if len(feats) != len(given):
        raise ConfigError(
            f"{len(given)} joints {list(given)} but {len(feats)} features {list(feats)}"
        )
    order = sorted(range(len(given)), key=lambda i: tree.movable.index(given[i]))
    out = {**fields, "arm_joints": tuple(given[i] for i in order),
           "joint_features": tuple(feats[i] for i in order)}  # fmt: skip
    out.setdefault("name", path.stem)
    stored = urdf if urdf.startswith(ERD_PREFIX) else str(path.resolve())
    return RobotSpec(urdf=stored, **{k: v for k, v in out.items() if k != "urdf"})


def load_robot_file(path: Path, **overrides: Any) -> RobotSpec:
    """The :class:`RobotSpec` a JSON/YAML robot file describes (overrides win).

    A relative ``urdf`` is relative to the robot file; a ``calibration`` likewise.

    Raises:
        ConfigError: Unreadable file or bad fields (names the file).
    """
    text = path.read_text()
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"robot file {path} is not valid JSON: {exc}") from exc
    else:
        data = parse_yaml(text, source=f"robot file {path}")
    if not isinstance(data, dict):
        raise ConfigError(f"robot file {path}: expected a mapping of robot fields")
    data = {**data, **overrides}
    for key in ("urdf", "calibration"):
        v = data.get(key)
        if v and not str(v).startswith(ERD_PREFIX) and not Path(str(v)).is_absolute():
            data[key] = str((path.parent / str(v)).resolve())
    try:
        if "urdf" in data and str(data.get("name", "")) not in ("panda", "so101"):
            urdf = str(data.pop("urdf"))
            return spec_from_urdf(urdf, **data)
        return spec_from_dict(data)
    except TypeError as exc:
        raise ConfigError(f"robot file {path}: {exc}") from exc


#: Keys older ``robot`` entries carry that the spec does not model.
_IGNORED_KEYS = frozenset({"state_gripper", "ee_pose_feature", "ee_pose_frame"})


def spec_from_dict(d: dict[str, Any]) -> RobotSpec:
    """The :class:`RobotSpec` of a ``robot`` entry of ``meta/rain/info.json`` or a robot file.

    An entry naming a preset (``panda``, ``franka_panda``, ``so101``) starts from the
    preset, so older entries with only ``name``/``urdf``/``ee_frame``/``arm_joints`` read.

    Raises:
        ConfigError: Unknown keys or missing required fields, named.
    """
    fields = {f.name for f in dataclasses.fields(RobotSpec)}
    unknown = sorted(set(d) - fields - _IGNORED_KEYS)
    if unknown:
        raise ConfigError(f"robot entry has unknown keys {unknown}; known: {sorted(fields)}")
    given = {k: v for k, v in d.items() if k in fields}
    for key in ("arm_joints", "joint_features", "acceleration"):
        if key in given:
            given[key] = tuple(given[key])
    base = PRESETS.get(ROBOT_ALIASES.get(str(d.get("name", "")), str(d.get("name", ""))))
    if base is not None:
        given.pop("name", None)
        return in_chain_order(override(base, given))
    missing = [k for k in ("name", "urdf", "ee_frame", "arm_joints") if k not in given]
    if missing:
        raise ConfigError(f"robot entry lacks {missing} (has {sorted(d)})")
    given.setdefault("joint_features", given["arm_joints"])
    try:
        return in_chain_order(RobotSpec(**given))
    except TypeError as exc:
        raise ConfigError(f"robot entry {d}: {exc}") from exc
