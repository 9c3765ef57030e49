"""Helpers shared by the annotator tests (imported by basename, like mcap_cases)."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from annotators.report import AnnotateSummary


def tree_hashes(root: Path) -> dict[str, str]:
    """SHA-256 of every file under ``root`` by relative path."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


@dataclass(frozen=True)
class Annotated:
    """The demo dataset before and after ``annotate`` with the tabletop registry."""

    src: Path
    out: Path
    summary: AnnotateSummary
    src_hashes: dict[str, str]


def box_of(mask: Any) -> tuple[int, int, int, int]:
    """Tight (x0, y0, x1, y1) box of a boolean mask, exclusive upper corner."""
    ys, xs = np.nonzero(mask)
    return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1


def iou(a: Any, b: Any) -> Any:
    """Per-frame IoU (T,) of two (T, H, W) masks (1 where both are empty)."""
    inter = (a & b).sum(axis=(1, 2))
    union = (a | b).sum(axis=(1, 2))
    return np.where(union > 0, inter / np.maximum(union, 1), 1.0)


class BoxTracker:
    """A plug-in tracker for tests: the seed box itself in every frame."""

    def track(self, frames: Any, *, seed_frame: int, box: tuple[int, int, int, int]) -> Any:
        out = np.zeros(frames.shape[:3], dtype=bool)
        out[:, box[1] : box[3], box[0] : box[2]] = True
        return out


def tiny_dataset(
    root: Path,
    *,
    state: bool = True,
    action: bool = True,
    nan_frame: int | None = None,
    gripper_events: bool = True,
    frames: int = 24,
) -> Path:
    """A one-episode LeRobot dataset (64 px camera, 7 joints + width, EE-delta actions)."""
    from dataset_tools.lerobot_io import DatasetWriter

    feats: dict[str, dict[str, Any]] = {
        "observation.images.front": {"dtype": "video", "shape": (64, 64, 3),
                                     "names": ["height", "width", "channels"]},
    }  # fmt: skip
    if state:
        names = [f"panda_joint{i}" for i in range(1, 8)] + ["gripper_width"]
        feats["observation.state"] = {"dtype": "float32", "shape": (8,), "names": names}
    if action:
        names = ["dx", "dy", "dz", "drx", "dry", "drz", "gripper"]
        feats["action"] = {"dtype": "float32", "shape": (7,), "names": names}
    rows = []
    for t in range(frames):
        closed = gripper_events and t >= frames // 2
        q = [0.0, -0.3 + 0.01 * t, 0.0, -2.2, 0.0, 1.9, 0.785]
        row: dict[str, Any] = {"observation.images.front": np.full((64, 64, 3), 8 * t, np.uint8)}
        if state:
            row["observation.state"] = np.array(q + [0.03 if closed else 0.08], np.float32)
            if nan_frame == t:
                row["observation.state"][1] = np.nan
        if action:
            a = np.zeros(7, np.float32)
            a[6] = 1.0 if closed else -1.0
            row["action"] = a
        rows.append(row)
    with DatasetWriter(root, fps=20, features=feats, robot_type="franka_panda") as w:
        w.add_episode(rows, "pick the thing")
    return root
