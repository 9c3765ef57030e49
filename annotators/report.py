"""What ``rrs annotate`` found: the summary, and subtask boundaries against ground truth.

Where the source carries a subtask table (the demo generator writes the true one), the
segmented subtasks are compared episode by episode: boundary error is the absolute
difference of ``end`` frames (the start of a subtask is the previous end + 1), interaction
error that of ``interaction_frame``, both in frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dataset_tools.rain_meta import Subtask


@dataclass(frozen=True)
class BoundaryReport:
    """Segmented subtasks against a ground-truth table.

    Attributes:
        episodes: Episodes compared (same number of subtasks in both tables).
        mismatched: Episodes whose subtask counts differ (not compared).
        subtasks: Subtasks compared.
        max_end_error: Largest |end - true end|, frames.
        mean_end_error: Mean |end - true end|, frames.
        max_interaction_error: Largest |interaction - true interaction|, frames.
        mean_interaction_error: Mean of the same, frames.
        label_agreement: Fraction of compared subtasks with the true action type and target.
    """

    episodes: int
    mismatched: tuple[int, ...]
    subtasks: int
    max_end_error: int
    mean_end_error: float
    max_interaction_error: int
    mean_interaction_error: float
    label_agreement: float


def compare_subtasks(found: list[Subtask], truth: list[Subtask]) -> BoundaryReport | None:
    """Compare two subtask tables; ``None`` when ``truth`` is empty."""
    if not truth:
        return None
    end_err: list[int] = []
    int_err: list[int] = []
    agree: list[bool] = []
    mismatched = []
    episodes = sorted({s.episode for s in truth} | {s.episode for s in found})
    compared = 0
    for ep in episodes:
        f = sorted((s for s in found if s.episode == ep), key=lambda s: s.index)
        t = sorted((s for s in truth if s.episode == ep), key=lambda s: s.index)
        if len(f) != len(t):
            mismatched.append(ep)
            continue
        compared += 1
        for a, b in zip(f, t, strict=True):
            end_err.append(abs(a.end - b.end))
            int_err.append(abs(a.interaction_frame - b.interaction_frame))
            agree.append(a.action_type == b.action_type and a.target == b.target)
    n = len(end_err)
    return BoundaryReport(
        episodes=compared,
        mismatched=tuple(mismatched),
        subtasks=n,
        max_end_error=max(end_err, default=0),
        mean_end_error=float(np.mean(end_err)) if n else 0.0,
        max_interaction_error=max(int_err, default=0),
        mean_interaction_error=float(np.mean(int_err)) if n else 0.0,
        label_agreement=float(np.mean(agree)) if n else 0.0,
    )


@dataclass
class AnnotateSummary:
    """What ``rrs annotate`` did (``--json`` writes it)."""

    src: str
    out: str
    episodes: int = 0
    frames: int = 0
    robot: str = ""
    action_space: str = ""
    subtasks: int = 0
    action_types: dict[str, int] = field(default_factory=dict)
    unnamed_targets: int = 0
    trailing_frames: int = 0
    masks: dict[str, str] = field(default_factory=dict)
    gripper: str = ""
    boundary: BoundaryReport | None = None
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def frames_per_second(self) -> float:
        """Annotated frames per second of wall time."""
        total = self.seconds.get("total", 0.0)
        return self.frames / total if total > 0 else 0.0

    def to_text(self) -> str:
        """A one-screen human summary."""
        s = self.seconds
        lines = [
            f"annotated dataset: {self.out} (from {self.src})",
            f"  episodes / frames : {self.episodes} / {self.frames}",
            f"  robot / actions   : {self.robot or '(none: EE from state)'} / {self.action_space}",
            f"  subtasks          : {self.subtasks} {self.action_types}",
        ]
        if self.unnamed_targets:
            lines.append(
                f"  unnamed targets   : {self.unnamed_targets} (give --registry to name them)"
            )
        if self.trailing_frames:
            lines.append(f"  trailing frames   : {self.trailing_frames} attached to last subtasks")
        if self.gripper:
            lines.append(f"  gripper           : {self.gripper}")
        lines.append(f"  masks             : {self.masks}")
        b = self.boundary
        if b is not None:
            lines.append(
                f"  vs ground truth   : {b.subtasks} subtasks in {b.episodes} episodes; end "
                f"error max {b.max_end_error} / mean {b.mean_end_error:.2f} frames; "
                f"interaction max {b.max_interaction_error} / mean "
                f"{b.mean_interaction_error:.2f}; type+target agree "
                f"{100 * b.label_agreement:.0f}%"
                + (f"; count differs in episodes {list(b.mismatched)}" if b.mismatched else "")
            )
        lines.append(
            f"  time              : {s.get('total', 0):.1f} s ({self.frames_per_second:.0f} "
            f"frames/s; open {s.get('open', 0):.1f} s, labels {s.get('labels', 0):.1f} s, "
            f"masks {s.get('masks', 0):.1f} s, write {s.get('write', 0):.1f} s)"
        )
        return "\n".join(lines)
