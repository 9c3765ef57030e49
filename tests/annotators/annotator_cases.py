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
