"""The candidate report: every candidate considered, accepted or rejected with its reason.

One row per (frame, subtask row) decision of the rules, plus the outcome of the stages
after them, in ``meta/rain/rrs_candidates.parquet``:

- a rule's :class:`~rrs.candidate_types.RejectReason` (``not_future``, ``hand_state``, ...);
- a retarget failure (``no_junction``, ``timing_failed``, ``ik_failed``);
- ``saturated`` (an approach action leaves the unit box), ``outside_workspace``;
- ``slots_full`` (the frame's K slots were taken by candidates drawn earlier);
- accepted rows carry their slot, junction, approach length and the approach actions
  (flattened (T, A), float32), which the validators replay and check.
"""

from __future__ import annotations

import enum
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from rrs._optional import require
from rrs.candidate_types import CandidateDecision

REPORT_FILE = "rrs_candidates.parquet"
SUMMARY_FILE = "rrs_report.json"


class StageReason(enum.Enum):
    """Rejections after the rules and the retarget."""

    SATURATED = "saturated"
    OUTSIDE_WORKSPACE = "outside_workspace"
    SLOTS_FULL = "slots_full"


_INT = ("episode", "frame", "subtask", "target_id", "slot", "junction_frame", "approach_steps")
_STR = ("action_type", "target", "held_object", "reason", "message")


class CandidateRows:
    """Column-wise rows of the report (cheap to append, pickled back from the workers)."""

    def __init__(self) -> None:
        self.cols: dict[str, list[Any]] = {
            k: [] for k in (*_INT, *_STR, "accepted", "junction_score", "approach")
        }

    def __len__(self) -> int:
        return len(self.cols["episode"])

    def add(
        self,
        episode: int,
        frame: int,
        d: CandidateDecision,
        *,
        reason: str = "",
        message: str = "",
        slot: int = -1,
        junction_frame: int = -1,
        junction_score: float = float("nan"),
        approach: np.ndarray | None = None,
    ) -> None:
        """Append the outcome of decision ``d`` at ``frame`` (accepted when ``slot >= 0``)."""
        row = {
            "episode": episode,
            "frame": frame,
            "subtask": d.subtask_index,
            "target_id": d.target_id,
            "slot": slot,
            "junction_frame": junction_frame,
            "approach_steps": 0 if approach is None else len(approach),
            "action_type": d.action_type,
            "target": d.target,
            "held_object": d.held_object,
            "reason": reason,
            "message": message,
            "accepted": slot >= 0,
            "junction_score": junction_score,
            "approach": [] if approach is None else np.asarray(approach, np.float32).ravel(),
        }
        for k, v in row.items():
            self.cols[k].append(v)

    def extend(self, other: CandidateRows) -> None:
        """Append another block of rows."""
        for k, v in other.cols.items():
            self.cols[k].extend(v)

    def reasons(self) -> Counter[str]:
        """Rejections by reason."""
        return Counter(
            r for r, a in zip(self.cols["reason"], self.cols["accepted"], strict=True) if not a
        )

    def accepted_by(self, column: str) -> Counter[str]:
        """Accepted label sets by the value of ``column`` (e.g. ``action_type``)."""
        return Counter(
            str(v) for v, a in zip(self.cols[column], self.cols["accepted"], strict=True) if a
        )

    def to_table(self) -> Any:
        """The rows as a pyarrow table."""
        pa = require("pyarrow")
        arrays = {k: pa.array(self.cols[k], pa.int64()) for k in _INT}
        arrays |= {k: pa.array(self.cols[k], pa.string()) for k in _STR}
        arrays["accepted"] = pa.array(self.cols["accepted"], pa.bool_())
        arrays["junction_score"] = pa.array(self.cols["junction_score"], pa.float64())
        arrays["approach"] = pa.array(
            [np.asarray(a, np.float32) for a in self.cols["approach"]], pa.list_(pa.float32())
        )
        return pa.table(arrays)

    def write(self, path: Path) -> None:
        """Write the rows as parquet (deterministic bytes for the same rows)."""
        require("pyarrow.parquet").write_table(self.to_table(), path, compression="zstd")


def read_report(path: Path) -> Any:
    """The report table of a dataset (pyarrow)."""
    return require("pyarrow.parquet").read_table(path)
