"""The toolkit's own metadata under ``meta/rain/`` (versioned; docs/data-contract.md).

Layout of ``<dataset root>/meta/rain/``:

- ``info.json``: schema version, action-type vocabulary, objects (id -> name),
  action-space description, robot description, logical shapes of flattened
  features, label parameters, cameras (intrinsics/extrinsics) when known.
- ``subtasks.json``: the per-episode subtask table (list of :class:`Subtask`).
- ``scene.xml``: the MuJoCo scene, when the dataset came from simulation.
- further reports (e.g. ``rrs_report.json``) written by later stages.

Only the standard library and numpy are used here, so the file can be read
anywhere the data engine's core runs.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from dataset_tools.output_paths import atomic_write_text
from rrs.core.errors import DatasetError

SCHEMA_VERSION = 1
RAIN_DIR = Path("meta") / "rain"

#: Default action-type vocabulary; ``label.action_type`` indexes into it.
DEFAULT_ACTION_TYPES: tuple[str, ...] = ("grasp", "release", "open", "close")


@dataclass(frozen=True)
class Subtask:
    """One row of the subtask table.

    Attributes:
        episode: Episode index in the dataset.
        index: Episode-local subtask index (0, 1, ...).
        start: First frame (inclusive, episode-local).
        end: Last frame (inclusive, episode-local): the end of the interaction.
        interaction_frame: Frame where the interaction happens (gripper closes for grasp,
            opens for release, the articulated joint reaches its goal for close/open).
        action_type: One of the dataset's action-type vocabulary.
        target: Object name of the subtask's target (object grasped, place region, or
            articulated object).
        target_id: Instance id of the target in the segmentation maps (0 if none).
        held_object: Name of the object held during the subtask ("" if the hand is empty).
    """

    episode: int
    index: int
    start: int
    end: int
    interaction_frame: int
    action_type: str
    target: str
    target_id: int
    held_object: str = ""


@dataclass(frozen=True)
class ActionSpace:
    """How the dataset's ``action`` feature is to be read.

    Attributes:
        kind: ``"ee_delta"`` (dpos 3, drot axis-angle 3, gripper) or ``"joint_absolute"``
            (joint targets + gripper).
        pos_scale: Metres per unit action for EE-delta position (LIBERO: 0.05).
        rot_scale: Radians per unit action for EE-delta rotation (LIBERO: 0.5).
        gripper_open: Action value that opens the gripper.
        gripper_closed: Action value that closes the gripper.
        frame: Frame the deltas are expressed in.
    """

    kind: str = "ee_delta"
    pos_scale: float = 0.05
    rot_scale: float = 0.5
    gripper_open: float = -1.0
    gripper_closed: float = 1.0
    frame: str = "base"


@dataclass
class RainMeta:
    """Everything under ``meta/rain/info.json`` plus the subtask table."""

    schema_version: int = SCHEMA_VERSION
    action_types: list[str] = field(default_factory=lambda: list(DEFAULT_ACTION_TYPES))
    objects: dict[int, str] = field(default_factory=dict)
    action_space: ActionSpace = field(default_factory=ActionSpace)
    robot: dict[str, Any] = field(default_factory=dict)
    shapes: dict[str, list[int]] = field(default_factory=dict)
    label_params: dict[str, Any] = field(default_factory=dict)
    cameras: dict[str, dict[str, Any]] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)
    subtasks: list[Subtask] = field(default_factory=list)

    def object_id(self, name: str) -> int:
        """Instance id of the object called ``name``; raises listing the known names."""
        for oid, oname in self.objects.items():
            if oname == name:
                return oid
        raise DatasetError(
            f"object {name!r} is not in meta/rain; known objects: {sorted(self.objects.values())}"
        )

    def action_type_index(self, name: str) -> int:
        """Index of ``name`` in the action-type vocabulary; raises listing the valid ones."""
        if name not in self.action_types:
            raise DatasetError(
                f"action type {name!r} is unknown; choose one of: {', '.join(self.action_types)}"
            )
        return self.action_types.index(name)

    def episode_subtasks(self, episode: int) -> list[Subtask]:
        """The subtasks of one episode, ordered by their index."""
        return sorted((s for s in self.subtasks if s.episode == episode), key=lambda s: s.index)


def write_rain_meta(root: str | Path, meta: RainMeta, *, scene_xml: str | None = None) -> None:
    """Write ``meta`` (and optionally the scene MJCF) under ``<root>/meta/rain/``.

    JSON is written with sorted keys so the same metadata gives the same bytes.
    """
    d = Path(root) / RAIN_DIR
    d.mkdir(parents=True, exist_ok=True)
    info = asdict(meta)
    subtasks = info.pop("subtasks")
    info["objects"] = {str(k): v for k, v in meta.objects.items()}
    atomic_write_text(d / "info.json", json.dumps(info, indent=2, sort_keys=True) + "\n")
    atomic_write_text(d / "subtasks.json", json.dumps(subtasks, indent=1, sort_keys=True) + "\n")
    if scene_xml is not None:
        atomic_write_text(d / "scene.xml", scene_xml)


def has_rain_meta(root: str | Path) -> bool:
    """Whether ``root`` carries a ``meta/rain/info.json``."""
    return (Path(root) / RAIN_DIR / "info.json").is_file()


def read_rain_meta(root: str | Path) -> RainMeta:
    """Read ``<root>/meta/rain/``; raises :class:`DatasetError` naming the bad file."""
    d = Path(root) / RAIN_DIR
    info_path = d / "info.json"
    if not info_path.is_file():
        raise DatasetError(
            f"{info_path} does not exist: {root} is not a RAIN dataset (if lerobot's edit "
            "tools wrote it, `rrs reattach DATASET --source SRC --out OUT` gives it back the "
            "meta/rain of the dataset it came from)"
        )
    try:
        info = json.loads(info_path.read_text())
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{info_path} is not valid JSON: {exc}") from exc
    version = info.get("schema_version")
    if version != SCHEMA_VERSION:
        raise DatasetError(
            f"{info_path}: schema_version {version!r} is not supported (expected {SCHEMA_VERSION})"
        )
    sub_path = d / "subtasks.json"
    try:
        rows = json.loads(sub_path.read_text()) if sub_path.is_file() else []
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{sub_path} is not valid JSON: {exc}") from exc
    try:
        return RainMeta(
            schema_version=version,
            action_types=list(info["action_types"]),
            objects={int(k): v for k, v in info.get("objects", {}).items()},
            action_space=ActionSpace(**info.get("action_space", {})),
            robot=dict(info.get("robot", {})),
            shapes={k: list(v) for k, v in info.get("shapes", {}).items()},
            label_params=dict(info.get("label_params", {})),
            cameras=dict(info.get("cameras", {})),
            extra=dict(info.get("extra", {})),
            subtasks=[Subtask(**r) for r in rows],
        )
    except (KeyError, TypeError) as exc:
        raise DatasetError(f"{d}: malformed RAIN metadata ({exc})") from exc


def read_scene_xml(root: str | Path) -> str | None:
    """The scene MJCF stored with a simulation dataset, or ``None``."""
    p = Path(root) / RAIN_DIR / "scene.xml"
    return p.read_text() if p.is_file() else None
