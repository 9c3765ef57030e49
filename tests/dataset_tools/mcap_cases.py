"""The recordings, mapping and helpers the dataset-tool tests share (fixtures: conftest.py)."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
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


def tree_digest(root: Path) -> str:
    """One hash of every file's relative path and bytes below ``root``."""
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.is_file():
            h.update(str(p.relative_to(root)).encode() + p.read_bytes())
    return h.hexdigest()


def write_mcap(path: Path, summary: Any, records: Sequence[Any]) -> None:
    """Write ``records`` ((schema, channel, message) as mcap's reader yields them) into a
    new ROS 2 MCAP file at ``path``, with the schemas and channels of ``summary``."""
    from mcap.writer import Writer

    with path.open("wb") as f:
        w = Writer(f)
        w.start(profile="ros2")
        sids = {sid: w.register_schema(s.name, s.encoding, s.data)
                for sid, s in summary.schemas.items()}  # fmt: skip
        cids = {cid: w.register_channel(c.topic, c.message_encoding, sids[c.schema_id])
                for cid, c in summary.channels.items()}  # fmt: skip
        for _, ch, msg in records:
            w.add_message(cids[ch.id], msg.log_time, msg.data, msg.publish_time)
        w.finish()

