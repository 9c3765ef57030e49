"""Robot descriptions by name, URDF or file: :func:`resolve_robot`, and the names around it.

:func:`resolve_robot` takes a preset name (:mod:`rrs.core.robot_presets`), a URDF path or a
robot file (JSON/YAML with the :class:`~rrs.core.robot_spec.RobotSpec` fields,
:mod:`rrs.core.robot_file`). The spec, the presets and the readers live in their own modules;
this one gathers the names the rest of the toolkit imports.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from rrs.core.errors import ConfigError
from rrs.core.robot_file import in_chain_order, load_robot_file, spec_from_dict, spec_from_urdf
from rrs.core.robot_presets import PRESETS, ROBOT_ALIASES, ROBOT_PRESETS, override
from rrs.core.robot_spec import JOINT_UNITS, RobotSpec
from rrs.core.urdf_paths import ERD_PREFIX, example_robot_data_dir, resolve_urdf

__all__ = ["ERD_PREFIX", "JOINT_UNITS", "PRESETS", "ROBOT_ALIASES", "ROBOT_PRESETS", "RobotSpec",
           "example_robot_data_dir", "resolve_robot", "resolve_urdf", "spec_from_dict"]  # fmt: skip


def resolve_robot(name_or_urdf: str, **overrides: Any) -> RobotSpec:
    """The robot a ``--robot`` value names, with field overrides applied.

    Args:
        name_or_urdf: A preset name (see :data:`PRESETS`), a URDF path (then ``ee_frame``
            must be given; ``arm_joints`` default to the URDF's movable joints but the
            gripper), or a robot file (``.json`` / ``.yaml`` with :class:`RobotSpec` fields).
        **overrides: :class:`RobotSpec` fields (``None`` values are ignored). Arm joints
            given for a URDF are put in its chain order (their features follow them).

    Raises:
        ConfigError: Unknown name (the message lists the presets), unknown override, a
            joint or frame the URDF does not have.
    """
    fields = {f.name for f in dataclasses.fields(RobotSpec)}
    bad = sorted(set(overrides) - fields)
    if bad:
        raise ConfigError(f"unknown robot option(s) {bad}; known: {sorted(fields)}")
    given = {k: v for k, v in overrides.items() if v is not None}
    key = ROBOT_ALIASES.get(name_or_urdf, name_or_urdf)
    if key in PRESETS:
        return in_chain_order(override(PRESETS[key], given))
    path = Path(name_or_urdf).expanduser()
    suffix = path.suffix.lower()
    if suffix in (".json", ".yaml", ".yml") and path.is_file():
        return load_robot_file(path, **given)
    if suffix == ".urdf" or name_or_urdf.startswith(ERD_PREFIX):
        return spec_from_urdf(name_or_urdf, **given)
    raise ConfigError(
        f"--robot {name_or_urdf!r} is neither a preset ({', '.join(sorted(PRESETS))}), "
        "a URDF file (.urdf, with --ee-frame) nor a robot file (.json/.yaml)"
    )
