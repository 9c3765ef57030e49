"""What ``rrs augment`` did: counts from the candidate report, time and throughput."""

from __future__ import annotations

from dataclasses import dataclass, field

from dataset_tools.candidate_report import CandidateRows
from rrs.core.candidate_types import RejectReason

_RULES = {r.value for r in RejectReason}


@dataclass
class AugmentSummary:
    """The summary ``rrs augment`` prints (and writes with ``--json``).

    Attributes:
        src: Source dataset.
        out: What was written (dataset, or shard directory).
        method: Approach method.
        slots: K.
        workers: Worker processes.
        shard: ``"I/N"`` or "" for a full run.
        episodes: Episodes processed.
        frames: Frames processed.
        candidates: Candidates considered (one per frame and subtask row).
        rule_passed: Candidates the rules accepted (then synthesised, or not).
        accepted: Label sets written.
        frames_with_label_sets: Frames with at least one valid slot.
        rejections: Rejections by reason.
        accepted_by_action_type: Label sets by action type.
        annotated: Whether the source was annotated first.
        annotated_from: What named the subtasks then (registry, recorded table, events).
        seconds: Wall time per stage (annotate, load, augment, write, total), s.
        acceptance_rate: Label sets per rule-passing candidate.
        frames_per_s: Frames per second of the load + augment stages.
        candidates_per_s: Candidates per second of the load + augment stages.
    """

    src: str
    out: str
    method: str
    slots: int
    workers: int
    shard: str = ""
    episodes: int = 0
    frames: int = 0
    candidates: int = 0
    rule_passed: int = 0
    accepted: int = 0
    frames_with_label_sets: int = 0
    rejections: dict[str, int] = field(default_factory=dict)
    accepted_by_action_type: dict[str, int] = field(default_factory=dict)
    annotated: bool = False
    annotated_from: str = ""
    seconds: dict[str, float] = field(default_factory=dict)
    acceptance_rate: float = 0.0
    frames_per_s: float = 0.0
    candidates_per_s: float = 0.0

    def count(self, rows: CandidateRows, frames: int, labelled_frames: int) -> None:
        """Fill the counts from the report rows."""
        reasons = rows.reasons()
        self.frames += frames
        self.candidates += len(rows)
        self.accepted += sum(rows.cols["accepted"])
        self.rule_passed += len(rows) - sum(n for r, n in reasons.items() if r in _RULES)
        self.frames_with_label_sets += labelled_frames
        for k, n in reasons.items():
            self.rejections[k] = self.rejections.get(k, 0) + n
        for k, n in rows.accepted_by("action_type").items():
            self.accepted_by_action_type[k] = self.accepted_by_action_type.get(k, 0) + n

    def finish(self) -> None:
        """Fill the derived figures (acceptance rate, throughput) from the counts and times."""
        self.acceptance_rate = self.accepted / self.rule_passed if self.rule_passed else 0.0
        sec = self.seconds.get("augment", 0.0) + self.seconds.get("load", 0.0)
        self.frames_per_s = self.frames / sec if sec > 0 else 0.0
        self.candidates_per_s = self.candidates / sec if sec > 0 else 0.0

    def empty_reason(self, *, unnamed: bool) -> str:
        """Why no label set was written, in one line (for :class:`EmptyOutputError`).

        Args:
            unnamed: Whether every subtask target of the source is unnamed (id 0).
        """
        top = ", ".join(
            f"{k} {n}"
            for k, n in sorted(self.rejections.items(), key=lambda kv: (-kv[1], kv[0]))[:3]
        )
        if unnamed:
            return (
                "every target is unnamed (no registry, no named subtask table): give "
                "--registry FILE, or annotate SRC with rrs annotate --registry"
            )
        if not self.candidates:
            return f"no candidates in {self.frames} frames: no episode has a future subtask"
        if not self.rule_passed:
            return f"none of {self.candidates} candidates passed the rules ({top})"
        return (
            f"all {self.rule_passed} rule-passing candidates were rejected ({top}); see "
            "--d-max, --percentile"
        )

    def to_text(self) -> str:
        """A one-screen human summary."""
        s = self.seconds
        per_frame = self.candidates / self.frames if self.frames else 0.0
        rej = ", ".join(
            f"{k} {n}" for k, n in sorted(self.rejections.items(), key=lambda kv: (-kv[1], kv[0]))
        )
        lines = [
            f"rrs augment ({self.method}, K={self.slots}, {self.workers} worker(s)"
            + (f", shard {self.shard}" if self.shard else "")
            + f"): {self.out}",
            f"  source            : {self.src}"
            + (f" (annotated first from {self.annotated_from})" if self.annotated else ""),
            f"  episodes / frames : {self.episodes} / {self.frames}",
            f"  candidates        : {self.candidates} ({per_frame:.2f} per frame), "
            f"{self.rule_passed} passed the rules",
            f"  label sets        : {self.accepted} on {self.frames_with_label_sets} frames "
            f"(acceptance {100 * self.acceptance_rate:.1f} % of rule-passing candidates)",
            f"  by action type    : {dict(sorted(self.accepted_by_action_type.items()))}",
            f"  rejections        : {rej or 'none'}",
            f"  time              : {s.get('total', 0):.1f} s (annotate {s.get('annotate', 0):.1f}"
            f", load {s.get('load', 0):.1f}, augment {s.get('augment', 0):.1f}, write "
            f"{s.get('write', 0):.1f})",
            f"  throughput        : {self.frames_per_s:.0f} frames/s, "
            f"{self.candidates_per_s:.0f} candidates/s",
        ]
        return "\n".join(lines)
