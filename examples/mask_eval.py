"""Masks and target names tracked from boxes, scored against the demo's simulator truth.

The demo data carries the simulator's segmentation; a copy without it is what a real
recording looks like. :func:`seed_boxes` draws the boxes a user would (each object's tight
box at frame 0, from the truth), ``rrs annotate --boxes`` tracks and names from them alone,
and :func:`mask_scores` / :func:`naming_scores` compare its output with the truth:

- IoU of *visible-only* masks (``map == id``) over every object-frame where the simulator
  shows the object with at least ``min_pixels`` pixels, pooled and per object kind
  (grasped object, plate, drawer);
- the share of grasp and release subtasks whose target name is the demo's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dataset_tools.rain_meta import RainMeta, read_rain_meta
from dataset_tools.segmentation import read_segmentation

#: Object kind per demo object name.
KINDS = {"red_cube": "object", "green_cylinder": "object", "blue_block": "object",
         "left_plate": "plate", "right_plate": "plate", "drawer": "drawer"}  # fmt: skip


def seed_boxes(truth: np.ndarray, objects: dict[int, str], *, episode: int, view: str,
               frame: int = 0) -> list[dict[str, object]]:  # fmt: skip
    """Seed-box rows (the ``boxes`` file format) of every object visible in ``truth[frame]``.

    Args:
        truth: The episode's simulator id maps (T, H, W).
        objects: Instance id -> name of the objects to seed.
        episode: Episode index.
        view: Camera name.
        frame: Episode-local frame the boxes are drawn in.
    """
    rows = []
    for oid, name in sorted(objects.items()):
        ys, xs = np.nonzero(truth[frame] == oid)
        if len(ys):
            box = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]
            rows.append({"episode": episode, "view": view, "frame": frame, "object": name,
                         "box": box})  # fmt: skip
    return rows


@dataclass
class MaskScores:
    """Per-object-frame IoUs by kind (``object``, ``plate``, ``drawer``)."""

    by_kind: dict[str, list[float]] = field(default_factory=dict)

    def add(self, kind: str, scores: Sequence[float]) -> None:
        """Append IoUs of one object's frames."""
        self.by_kind.setdefault(kind, []).extend(float(s) for s in scores)

    @property
    def pooled(self) -> float:
        """Mean IoU over every object-frame."""
        allv = [s for v in self.by_kind.values() for s in v]
        return float(np.mean(allv)) if allv else float("nan")

    def to_text(self) -> str:
        """One line: pooled and per-kind mean IoU with counts."""
        kinds = " ".join(f"{k} {np.mean(v):.3f} (n={len(v)})" for k, v in self.by_kind.items())
        return f"pooled {self.pooled:.3f}  {kinds}"


def mask_scores(truth_root: Path, out_root: Path, view: str, names: Sequence[str], *,
                spans: Sequence[tuple[int, int]], min_pixels: int = 4) -> MaskScores:  # fmt: skip
    """IoU of ``out_root``'s id maps against ``truth_root``'s, per object-frame.

    Objects are matched by name: each dataset's ``meta/rain`` objects give its ids (an
    annotated recording numbers its objects in the order it meets them).

    Args:
        truth_root: The dataset with simulator segmentation.
        out_root: The annotated copy (tracked ``label.segmentation.<view>``).
        view: Camera name.
        names: Names of the scored objects.
        spans: (start, stop) dataset rows of the scored episodes (the same in both).
        min_pixels: An object-frame counts when the truth shows this many pixels.
    """
    t_ids = {n: i for i, n in read_rain_meta(truth_root).objects.items()}
    o_ids = {n: i for i, n in read_rain_meta(out_root).objects.items()}
    res = MaskScores()
    for a, b in spans:
        truth = read_segmentation(truth_root, view, start=a, stop=b)
        got = read_segmentation(out_root, view, start=a, stop=b)
        for name in names:
            if name not in t_ids:
                continue
            t, g = truth == t_ids[name], got == o_ids.get(name, -1)
            seen = t.sum(axis=(1, 2)) >= min_pixels
            if not seen.any():
                continue
            inter = (t & g).sum(axis=(1, 2))[seen]
            union = (t | g).sum(axis=(1, 2))[seen]
            res.add(KINDS.get(name, "other"), inter / union)
    return res


def naming_scores(truth: RainMeta, out: RainMeta) -> tuple[int, int, list[str]]:
    """(correct, total, mismatches) over the demo's grasp and release subtasks.

    A subtask of the annotated dataset is matched to the demo's by episode and interaction
    frame (within 3 frames); a demo subtask with no match counts as wrong.
    """
    ok, total, bad = 0, 0, []
    for s in truth.subtasks:
        if s.action_type not in ("grasp", "release"):
            continue
        total += 1
        match = [r for r in out.subtasks if r.episode == s.episode
                 and r.action_type == s.action_type
                 and abs(r.interaction_frame - s.interaction_frame) <= 3]  # fmt: skip
        if match and match[0].target == s.target:
            ok += 1
        else:
            got = match[0].target if match else "no subtask"
            bad.append(f"episode {s.episode} {s.action_type}@{s.interaction_frame}: "
                       f"{s.target} -> {got}")  # fmt: skip
    return ok, total, bad
