"""``rrs info DATASET``: what a LeRobot/RAIN dataset holds, read from its files.

Reads ``meta/info.json``, ``meta/rain/`` and, for the RRS acceptance, the
``label.rrs.valid`` column of the data files (K slots per frame; a slot is valid when
its value is non-zero). Nothing is decoded, so it is quick on large datasets.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools.integrity import find_problems
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import RAIN_DIR, has_rain_meta, read_rain_meta
from rrs.core._optional import require
from rrs.core.errors import DatasetError

RRS_VALID = "label.rrs.valid"


@dataclass
class DatasetInfo:
    """Summary of a dataset (``rrs info``)."""

    root: str
    episodes: int = 0
    frames: int = 0
    fps: float = 0.0
    robot_type: str | None = None
    tasks: int = 0
    features: dict[str, dict[str, Any]] = field(default_factory=dict)
    labels: list[str] = field(default_factory=list)
    rain: dict[str, Any] = field(default_factory=dict)
    rrs: dict[str, float] | None = None
    disk_bytes: dict[str, int] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)

    def to_text(self) -> str:
        """A one-screen human summary."""
        mb = {k: v / 2**20 for k, v in self.disk_bytes.items()}
        lines = [
            f"dataset {self.root}",
            f"  episodes {self.episodes}, frames {self.frames} at {self.fps:g} Hz, "
            f"{self.tasks} task(s), robot {self.robot_type}",
            f"  disk {mb.get('total', 0):.1f} MiB (data {mb.get('data', 0):.1f}, videos "
            f"{mb.get('videos', 0):.1f}, meta {mb.get('meta', 0):.1f})",
            "  features:",
        ]
        for k, f in self.features.items():
            logical = f" (logical {f['logical_shape']})" if "logical_shape" in f else ""
            names = f" {' '.join(f['names'])}" if f.get("names") else ""
            lines.append(f"    {k:<36} {f['dtype']:<8} {f['shape']}{logical}{names}")
        lines.append(f"  labels: {', '.join(self.labels) if self.labels else 'none'}")
        if self.rain:
            robot = self.rain.get("robot") or "none"
            units = f" ({self.rain['joint_units']})" if self.rain.get("joint_units") else ""
            r = self.rain
            files = ", ".join(r["files"])
            lines.append(f"  meta/rain: robot {robot}{units}, action space {r['action_space']}, "
                         f"{r['subtasks']} subtask rows, files: {files}")  # fmt: skip
        if self.rrs is not None:
            r = self.rrs
            lines.append(f"  RRS acceptance: {r['frames_valid']:.0f}/{r['frames']:.0f} frames "
                         f"({100 * r['frame_fraction']:.1f}%) with a valid label set, "
                         f"{r['slots_valid']:.0f}/{r['slots']:.0f} slots "
                         f"({100 * r['slot_fraction']:.1f}%)")  # fmt: skip
        lines += [f"  input problem: {p}" for p in self.problems]
        return "\n".join(lines)


def _size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) if path.is_dir() else 0


def rrs_acceptance(root: Path) -> dict[str, float]:
    """Frames with at least one valid RRS slot, and valid slots, over the whole dataset."""
    pq = require("pyarrow.parquet")
    rows = []
    for f in sorted((root / "data").rglob("*.parquet")):
        try:
            col = pq.read_table(f, columns=[RRS_VALID]).column(RRS_VALID).to_pylist()
        except (OSError, ValueError, KeyError) as exc:
            raise DatasetError(f"{f}: cannot read {RRS_VALID} ({exc})") from exc
        rows += col
    valid = np.asarray(rows, dtype=float).reshape(len(rows), -1) != 0
    frames, slots = valid.shape[0], valid.size
    fv, sv = int(valid.any(axis=1).sum()), int(valid.sum())
    return {"frames": frames, "frames_valid": fv, "frame_fraction": fv / max(frames, 1),
            "slots": slots, "slots_valid": sv, "slot_fraction": sv / max(slots, 1)}  # fmt: skip


def dataset_info(root: str | Path) -> DatasetInfo:
    """Read the summary of the dataset at ``root``.

    Raises:
        DatasetError: ``root`` has no ``meta/info.json``, or its RAIN metadata is malformed.
    """
    root = Path(root)
    info = read_lerobot_info(root)
    out = DatasetInfo(
        root=str(root),
        episodes=info.total_episodes,
        frames=info.total_frames,
        fps=int(info.fps) if info.fps.is_integer() else info.fps,
        robot_type=info.robot_type,
        tasks=info.total_tasks,
    )
    meta = read_rain_meta(root) if has_rain_meta(root) else None
    for key, ft in info.features.items():
        entry: dict[str, Any] = {"dtype": ft.dtype, "shape": list(ft.shape)}
        if ft.names and not ft.is_media and len(ft.names) <= 16:
            entry["names"] = list(ft.names)
        if meta is not None and key in meta.shapes:
            entry["logical_shape"] = meta.shapes[key]
        out.features[key] = entry
    out.labels = sorted(k for k in out.features if k.startswith("label."))
    if meta is not None:
        rain_dir = root / RAIN_DIR
        out.rain = {
            "action_space": meta.action_space.kind,
            "robot": str(meta.robot.get("name", "")),
            "joint_units": str(meta.robot.get("joint_units", "")),
            "subtasks": len(meta.subtasks),
            "files": sorted(str(p.relative_to(rain_dir)) for p in rain_dir.iterdir()),
        }
    problems = find_problems(root, videos=False)
    out.problems = [p.message for p in problems]
    if RRS_VALID in out.features and not any(p.check in ("files", "columns") for p in problems):
        out.rrs = rrs_acceptance(root)
    parts = {"data": _size(root / "data"), "videos": _size(root / "videos"),
             "meta": _size(root / "meta")}  # fmt: skip
    out.disk_bytes = {**parts, "total": _size(root)}
    return out
