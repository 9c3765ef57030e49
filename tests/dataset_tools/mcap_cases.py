"""The recordings and mapping the dataset-tool tests share (see conftest.py for fixtures)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dataset_tools.bag_synth import FINGER, JOINTS, SynthBag, SynthCamera
from dataset_tools.mapping import McapMapping, mapping_from_dict

FRONT = "/front/image_raw"
WRIST = "/wrist/image/compressed"
POSE = "/ee_pose"

#: Raw front camera at 30 Hz with 3 ms jitter and 0.3 s missing; JPEG wrist camera at
#: 15 Hz; joint states at 100 Hz with 2 ms jitter; EE poses at 100 Hz.
MAIN_BAG = SynthBag(
    cameras=(SynthCamera(FRONT, 30.0, jitter_s=0.003, gap_s=(0.5, 0.8)),
             SynthCamera(WRIST, 15.0, compressed=True, jitter_s=0.002)),
    duration_s=2.0, joint_jitter_s=0.002, pose_topic=POSE, seed=1,
)  # fmt: skip
WRIST_TOL = 0.04


def mapping_dict(**overrides: Any) -> dict[str, Any]:
    """The mapping of :data:`MAIN_BAG` as parsed YAML/TOML, with top-level overrides."""
    d: dict[str, Any] = {
        "fps": 30,
        "task": "put the block on the plate",
        "robot": {"name": "franka_panda", "ee_frame": "panda_hand_tcp",
                  "urdf": "example-robot-data:panda_description/urdf/panda.urdf",
                  "base_frame": "panda_link0"},
        "cameras": {"front": {"topic": FRONT},
                    "wrist": {"topic": WRIST, "tolerance_s": WRIST_TOL}},
        "joints": {"topic": "/joint_states", "names": list(JOINTS)},
        "gripper": {"topic": "/joint_states", "joint": FINGER, "scale": 2.0, "open": 0.08,
                    "closed": 0.0},
        "ee_pose": {"topic": POSE},
    }  # fmt: skip
    d.update(overrides)
    return d


def mapping(**overrides: Any) -> McapMapping:
    """:func:`mapping_dict` validated."""
    return mapping_from_dict(mapping_dict(**overrides))


def leftovers(parent: Path) -> list[str]:
    """Temporary siblings an interrupted write would leave in ``parent``."""
    return sorted(p.name for p in parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name)
