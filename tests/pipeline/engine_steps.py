"""Steps the whole-engine tests share: annotate, augment, joint limits, a short RAIN-tiny run."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from rrs.cli import main

#: ``rrs validate`` checks of joint-absolute label sets (each must check every label set).
JOINT_CHECKS = ("label_sets.chunks", "label_sets.gripper", "trajectory.joint_limits",
                "trajectory.joint_continuity", "trajectory.ik_residual",
                "trajectory.reaches")  # fmt: skip


def annotate_from_boxes(src: Path, work: Path, *, robot: str, boxes: Path) -> Path:
    """``rrs annotate SRC --robot R --registry tabletop --boxes B`` into ``work/labelled``."""
    out = work / "labelled"
    argv = ["annotate", str(src), "--out", str(out), "--robot", robot,
            "--registry", "tabletop", "--boxes", str(boxes), "--quiet",
            "--json", str(work / "annotate.json")]  # fmt: skip
    assert main(argv) == 0
    return out


def augment(labelled: Path, work: Path) -> Path:
    """``rrs augment LABELLED`` (every default) into ``work/rrs``."""
    out = work / "rrs"
    argv = ["augment", str(labelled), "--out", str(out), "--quiet",
            "--json", str(work / "augment.json")]  # fmt: skip
    assert main(argv) == 0
    return out


def urdf_limits(urdf: str | Path, joints: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) positions of ``joints`` (rad) as the URDF's ``<limit>`` elements say.

    Read from the file itself (top-level ``<joint>`` elements; ``<transmission>`` blocks
    repeat joint names without limits), independently of the engine's kinematics.
    """
    by_name = {j.get("name"): j for j in ET.parse(urdf).getroot().findall("joint")}
    lower, upper = [], []
    for name in joints:
        limit = by_name[name].find("limit")
        if limit is None:
            raise ValueError(f"{urdf}: joint {name!r} has no <limit>")
        lower.append(float(limit.get("lower", "nan")))
        upper.append(float(limit.get("upper", "nan")))
    return np.array(lower), np.array(upper)


def train_rain_tiny(dataset: Path, run: Path) -> tuple[dict[str, Any], Any]:
    """``rrs train DATASET --preset rain-tiny`` for 2 + 1 steps; its summary and the policy.

    Checks the run finished with finite losses and that the written checkpoint loads.
    """
    from rain_model.policy import RainPolicy

    summary = run.parent / f"{run.name}.json"
    argv = ["train", str(dataset), "--preset", "rain-tiny", "--out", str(run),
            "--stage1-steps", "2", "--stage2-steps", "1", "--groups-per-batch", "2",
            "--frames-per-group", "2", "--num-workers", "0", "--json", str(summary)]  # fmt: skip
    assert main(argv) == 0
    data = json.loads(summary.read_text())
    assert data["finished"] and data["steps"] == 3, data
    losses = [v for head in data["last_losses"].values() for v in head.values()]
    assert losses and all(math.isfinite(v) for v in losses), data["last_losses"]
    return data, RainPolicy.from_pretrained(run)
