"""The candidate report: every candidate considered, accepted or rejected with its reason.

One row per (frame, subtask row) decision of the rules, plus the outcome of the stages
after them, in ``meta/rain/rrs_candidates.json``:

- a rule's :class:`~rrs.core.candidate_types.RejectReason` (``not_future``, ``hand_state``, ...);
- a retarget failure (``no_junction``, ``timing_failed``, ``ik_failed``);
- a failed trajectory check (:mod:`validators.trajectory`): ``limits_exceeded``,
  ``junction_discontinuity``, ``saturated`` (an approach action leaves the unit box),
  ``outside_workspace``;
- ``slots_full`` (the frame's K slots were taken by candidates drawn earlier);
- accepted rows carry their slot, junction, approach length and the approach actions
  (flattened (T, A), float32), which the validators replay and check.

The file is an *episode table*: a list with one object per episode (``"episode"`` and the
columns of its rows; frames are episode-local), so ``rrs split``, ``rrs merge`` and
``rrs delete-episodes`` re-index it with the episodes (:mod:`dataset_tools.rain_carry`).
"""

from __future__ import annotations

import enum
import json
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from rrs.core.candidate_types import CandidateDecision
from rrs.core.errors import DatasetError

REPORT_FILE = "rrs_candidates.json"
SUMMARY_FILE = "rrs_report.json"


class StageReason(enum.Enum):
    """Rejections after the rules and the retarget."""

    LIMITS_EXCEEDED = "limits_exceeded"
    JUNCTION_DISCONTINUITY = "junction_discontinuity"
    SATURATED = "saturated"
    OUTSIDE_WORKSPACE = "outside_workspace"
    SLOTS_FULL = "slots_full"
    JOINT_LIMITS = "joint_limits_exceeded"
    IK_RESIDUAL = "ik_residual"
    MISSES_REFERENCE = "misses_reference"


#: Trajectory check name -> the rejection it causes.
CHECK_REASONS: dict[str, str] = {
    "limits": StageReason.LIMITS_EXCEEDED.value,
    "continuity": StageReason.JUNCTION_DISCONTINUITY.value,
    "saturation": StageReason.SATURATED.value,
    "workspace": StageReason.OUTSIDE_WORKSPACE.value,
    "min_distance": "too_close",
    "joint_limits": StageReason.JOINT_LIMITS.value,
    "joint_continuity": StageReason.JUNCTION_DISCONTINUITY.value,
    "ik_residual": StageReason.IK_RESIDUAL.value,
    "reaches": StageReason.MISSES_REFERENCE.value,
}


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

    def by_episode(self) -> dict[int, CandidateRows]:
        """The rows split by episode (in order of first appearance)."""
        per: dict[int, CandidateRows] = {}
        for i, e in enumerate(self.cols["episode"]):
            part = per.setdefault(int(e), CandidateRows())
            for k, col in self.cols.items():
                part.cols[k].append(col[i])
        return per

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

    def episode_docs(self) -> list[dict[str, Any]]:
        """One object per episode with the columns of its rows (NaN scores as null)."""
        eps = self.cols["episode"]
        out: list[dict[str, Any]] = []
        for i, e in enumerate(eps):
            if not out or out[-1]["episode"] != e:
                out.append({"episode": int(e), **{k: [] for k in self.cols if k != "episode"}})
            doc = out[-1]
            for k, col in self.cols.items():
                if k == "approach":
                    doc[k].append(np.asarray(col[i], np.float32).ravel().tolist())
                elif k == "junction_score":
                    doc[k].append(None if np.isnan(col[i]) else float(col[i]))
                elif k != "episode":
                    doc[k].append(col[i])
        return out

    @classmethod
    def from_docs(cls, docs: list[dict[str, Any]]) -> CandidateRows:
        """Inverse of :meth:`episode_docs`."""
        rows = cls()
        for doc in docs:
            n = len(doc["frame"])
            rows.cols["episode"].extend([int(doc["episode"])] * n)
            for k in rows.cols:
                if k == "approach":
                    rows.cols[k].extend(np.asarray(a, np.float32) for a in doc[k])
                elif k == "junction_score":
                    rows.cols[k].extend(np.nan if v is None else float(v) for v in doc[k])
                elif k != "episode":
                    rows.cols[k].extend(doc[k])
        return rows

    def write(self, path: Path) -> None:
        """Write the rows as an episode table (sorted keys: the same rows give the same bytes)."""
        text = json.dumps(self.episode_docs(), sort_keys=True, separators=(",", ":"))
        Path(path).write_text(text + "\n")


class ReportFile:
    """The episode table of :meth:`CandidateRows.write`, appended one block at a time.

    The bytes equal those :meth:`CandidateRows.write` gives for all rows at once.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.path.write_text("[")
        self._first = True

    def add(self, rows: CandidateRows) -> None:
        """Append the next rows (whole episodes, in order)."""
        with self.path.open("a") as f:
            for doc in rows.episode_docs():
                text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
                f.write(("" if self._first else ",") + text)
                self._first = False

    def close(self) -> None:
        """End the table."""
        with self.path.open("a") as f:
            f.write("]\n")


def read_report(path: Path) -> CandidateRows:
    """The report rows of a dataset or shard."""
    try:
        docs = json.loads(Path(path).read_text())
        return CandidateRows.from_docs(docs)
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise DatasetError(f"{path}: malformed candidate report ({exc})") from exc
