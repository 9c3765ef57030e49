"""``rrs import-mcap``: ROS 2 recordings (MCAP) -> a LeRobot v3.0 dataset with ``meta/rain/``.

Features written (J arm joints from the mapping, in its order):

- ``observation.images.<camera>``: (H, W, 3) video, RGB;
- ``observation.state``: (J + 1,) float32, joint positions then the gripper value
  (``gripper.scale`` * the gripper joint's position);
- ``action``: (J + 1,) float32, joint-absolute: action k is the state of frame k + 1,
  the last frame's action its own state (hold);
- ``observation.ee_pose``: (7,) float32 position (m) + quaternion (x, y, z, w), when the
  mapping names a PoseStamped topic (its ``frame_id`` is recorded as the pose frame);
- ``label.stamp_ns``: (1,) int64, the frame's time in the recording (its reference image).

``meta/rain/info.json`` describes the joint-absolute action space (gripper open/closed
values from the mapping), the robot (URDF, EE frame, arm joints), the mapping, and one
row per episode (bag, window, frames, drops) under ``extra.episodes``. Everything is
planned before anything is written, and the dataset is written atomically.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from dataset_tools import schema
from dataset_tools.lerobot_io import DatasetWriter, check_output_path
from dataset_tools.mapping import McapMapping
from dataset_tools.mcap_frames import EpisodeFrames, image_shape
from dataset_tools.mcap_plan import EpisodePlan, plan_bag
from dataset_tools.rain_meta import ActionSpace, RainMeta, write_rain_meta
from dataset_tools.rosbag2 import open_recording
from rrs.core.errors import ConfigError, DatasetError


@dataclass
class ImportSummary:
    """What ``rrs import-mcap`` did."""

    out: str
    bags: int = 0
    episodes: int = 0
    frames: int = 0
    fps: int = 0
    dropped: dict[str, int] = field(default_factory=dict)
    features: dict[str, list[int]] = field(default_factory=dict)
    empty_windows: int = 0
    seconds: float = 0.0

    def to_text(self) -> str:
        """A one-screen human summary."""
        drops = sum(self.dropped.values())
        lines = [f"imported {self.bags} bag(s) -> {self.out}",
                 f"  episodes : {self.episodes} ({self.frames} frames at {self.fps} Hz)",
                 f"  dropped  : {drops} frame(s)" + (f" {self.dropped}" if drops else ""),
                 f"  time     : {self.seconds:.1f} s "
                 f"({self.frames / max(self.seconds, 1e-9):.1f} frames/s)",
                 "  features :"]  # fmt: skip
        if self.empty_windows:
            lines.insert(2, f"  skipped  : {self.empty_windows} marker window(s) without frames")
        lines += [f"    {k:<32} {v}" for k, v in self.features.items()]
        return "\n".join(lines)


def features(m: McapMapping, shapes: dict[str, tuple[int, int, int]]) -> dict[str, dict[str, Any]]:
    """The lerobot features of an import (see the module docstring)."""
    feats: dict[str, dict[str, Any]] = {
        f"observation.images.{c.name}": {"dtype": "video", "shape": shapes[c.name],
                                         "names": ["height", "width", "channels"]}
        for c in m.cameras
    }  # fmt: skip
    names = [*m.joints.names, "gripper"]
    feats["observation.state"] = {"dtype": "float32", "shape": (len(names),), "names": names}
    feats["action"] = {"dtype": "float32", "shape": (len(names),), "names": list(names)}
    if m.ee_pose is not None:
        feats["observation.ee_pose"] = {
            "dtype": "float32",
            "shape": (7,),
            "names": ["x", "y", "z", "qx", "qy", "qz", "qw"],
        }
    feats[schema.STAMP_NS] = {"dtype": "int64", "shape": (1,), "names": None}
    return feats


def rain_meta(m: McapMapping, plans: Sequence[EpisodePlan]) -> RainMeta:
    """``meta/rain`` of an import: joint-absolute action space, robot, per-episode rows."""
    g = m.gripper
    robot: dict[str, Any] = {
        "name": m.robot.name, "urdf": m.robot.urdf, "ee_frame": m.robot.ee_frame,
        "base_frame": m.robot.base_frame, "arm_joints": list(m.joints.names),
        "gripper_joint": g.joint, "state_gripper": f"{g.scale} x position of {g.joint}",
        "joint_features": list(m.joints.names), "joint_units": "rad",
        "gripper_feature": "gripper", "gripper_open": g.open, "gripper_closed": g.closed,
    }  # fmt: skip
    if m.ee_pose is not None:
        robot["ee_pose_feature"] = "observation.ee_pose"
        robot["ee_pose_frame"] = plans[0].pose_frame
    rows = [{"episode": i, "bag": p.bag.name, "task": p.task, "frames": p.frames,
             "window_ns": [p.window.start_ns, p.window.end_ns],
             "first_stamp_ns": int(p.stamps_ns[0]), "dropped": p.dropped}
            for i, p in enumerate(plans)]  # fmt: skip
    return RainMeta(
        action_space=ActionSpace(kind="joint_absolute", pos_scale=1.0, rot_scale=1.0,
                                 gripper_open=g.open, gripper_closed=g.closed,
                                 frame=m.robot.base_frame or "base"),
        robot=robot,
        cameras={c.name: dict(c.calibration) for c in m.cameras if c.calibration},
        shapes={schema.STAMP_NS: [1]},
        extra={"source": "ros2_mcap", "mapping": m.to_dict(), "episodes": rows,
               "action": "joint-absolute: action k = state of frame k + 1 (last frame: "
                         "its own state)"},
    )  # fmt: skip


def import_mcap(bags: Sequence[str | Path], mapping: McapMapping, *, out: str | Path,
                overwrite: bool = False, progress: bool = True, repo_id: str | None = None,
                inputs: Sequence[str | Path] = ()) -> ImportSummary:  # fmt: skip
    """Import ROS 2 recordings into a new LeRobot v3.0 dataset at ``out``.

    Every bag is read and synchronised first (pass 1), so a bad bag fails before anything
    is written; then each episode's images are decoded in one pass over its window and
    written. ``out`` appears only when complete.

    Raises:
        ConfigError: no bags, ``out`` exists without ``overwrite`` or overlaps an input
            (``bags`` and ``inputs``, e.g. the mapping file), or a mapping problem.
        DatasetError: a bag is broken or does not match the mapping (see
            :func:`dataset_tools.mcap_plan.plan_bag`), or no frame could be matched.
    """
    t0 = time.perf_counter()
    paths = [Path(b) for b in bags]
    inputs = [*paths, *inputs]
    out = check_output_path(out, overwrite=overwrite, inputs=inputs)
    if not paths:
        raise ConfigError("import-mcap: no bag given")
    summary = ImportSummary(out=str(out), bags=len(paths), fps=mapping.fps)
    per_bag: list[tuple[Path, list[EpisodePlan]]] = []
    shapes: dict[str, tuple[int, int, int]] = {}
    dropped: Counter[str] = Counter()
    for path in tqdm(paths, desc="reading bags", unit="bag", disable=not progress):
        with open_recording(path) as bag:
            plans = plan_bag(bag, mapping)
            for p in plans:
                dropped.update(p.dropped)
            summary.empty_windows += sum(1 for p in plans if not p.frames)
            plans = [p for p in plans if p.frames]
            if plans and not shapes:
                shapes = {c.name: image_shape(bag, plans[0], c) for c in mapping.cameras}
        per_bag.append((path, plans))
    all_plans = [p for _, plans in per_bag for p in plans]
    if not all_plans:
        raise DatasetError(f"no frame of {len(paths)} bag(s) could be matched: {dict(dropped)}")
    feats = features(mapping, shapes)
    bar = tqdm(total=sum(p.frames for p in all_plans), desc="writing", unit="frame",
               disable=not progress)  # fmt: skip
    with DatasetWriter(out, fps=mapping.fps, features=feats, repo_id=repo_id or f"rain/{out.name}",
                       robot_type=mapping.robot.name, overwrite=overwrite,
                       inputs=inputs) as writer:  # fmt: skip
        for path, plans in per_bag:
            with open_recording(path) as bag:
                for p in plans:
                    writer.add_episode(EpisodeFrames(bag, p, mapping, shapes), p.task)
                    bar.update(p.frames)
        write_rain_meta(writer.root, rain_meta(mapping, all_plans))
    bar.close()
    summary.episodes = len(all_plans)
    summary.frames = sum(p.frames for p in all_plans)
    summary.dropped = dict(dropped)
    summary.features = {k: list(v["shape"]) for k, v in feats.items()}
    summary.seconds = time.perf_counter() - t0
    return summary
