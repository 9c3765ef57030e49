"""How far a tracked object's masks can be trusted, from the masks alone.

Any tracker (OpenCV's colour template, SAM 2, a plug-in) can lose an object: the mask
empties, jumps to a look-alike, or swells over the table. This scores an object's masks in
one episode without the tracker's internals, so every tracker is judged the same way. A
frame is *plausible* when the object's mask is

- present (non-empty),
- of an area within ``[1/area_factor, area_factor]`` times its seed frame's, and
- centred within ``max_jump`` (a fraction of the image diagonal) of the last plausible
  frame's centre (objects move smoothly at 10-30 Hz; a look-alike is elsewhere).

The confidence is the fraction of plausible frames. A masked-out hidden object (the gripper
over it) lowers it too: the figure says how much of the episode has a mask to learn from.
An object below ``trusted`` in some episode is listed by name, episode and view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError


@dataclass(frozen=True)
class ConfidenceRule:
    """What makes a frame's mask plausible (see the module docstring)."""

    area_factor: float = 4.0
    max_jump: float = 0.25
    trusted: float = 0.5

    def __post_init__(self) -> None:
        if self.area_factor <= 1 or not 0 < self.max_jump <= 1 or not 0 <= self.trusted <= 1:
            raise ConfigError(f"invalid ConfidenceRule {self}: area_factor > 1, max_jump and "
                              "trusted in (0, 1]")  # fmt: skip


#: The rule ``rrs annotate`` scores tracked masks with.
DEFAULT_RULE = ConfidenceRule()


@dataclass(frozen=True)
class MaskConfidence:
    """One object's masks in one episode of one view.

    Attributes:
        frames: Frames scored. plausible: Plausible frames (module docstring).
        empty: Frames with no mask. jumps: Frames whose mask centre left the last
            plausible one by more than ``max_jump``. area: Frames of implausible area.
    """

    frames: int
    plausible: int
    empty: int
    jumps: int
    area: int

    @property
    def confidence(self) -> float:
        """Fraction of plausible frames, in [0, 1]."""
        return self.plausible / self.frames if self.frames else 0.0

    def __add__(self, other: MaskConfidence) -> MaskConfidence:
        return MaskConfidence(self.frames + other.frames, self.plausible + other.plausible,
                              self.empty + other.empty, self.jumps + other.jumps,
                              self.area + other.area)  # fmt: skip

    def to_dict(self) -> dict[str, float | int]:
        """JSON-ready, for ``meta/rain``."""
        return {"confidence": round(self.confidence, 4), "frames": self.frames,
                "empty": self.empty, "jumps": self.jumps, "area": self.area}  # fmt: skip


def mask_confidence(masks: NDArray[np.bool_], seed_frame: int, *,
                    rule: ConfidenceRule = DEFAULT_RULE) -> MaskConfidence:  # fmt: skip
    """Score an object's masks (T, H, W) of one episode, seeded at ``seed_frame``."""
    m = np.asarray(masks, dtype=bool)
    if m.ndim != 3 or not 0 <= seed_frame < len(m):
        raise ConfigError(f"masks (T, H, W) and a seed frame inside them expected, got "
                          f"{m.shape} and frame {seed_frame}")  # fmt: skip
    area = m.sum(axis=(1, 2)).astype(np.float64)
    ys, xs = np.arange(m.shape[1]), np.arange(m.shape[2])
    with np.errstate(invalid="ignore", divide="ignore"):
        cy = m.sum(axis=2) @ ys / area
        cx = m.sum(axis=1) @ xs / area
    seed_area = max(area[seed_frame], 1.0)
    ratio = area / seed_area
    sized = (ratio >= 1.0 / rule.area_factor) & (ratio <= rule.area_factor)
    reach = rule.max_jump * math.hypot(m.shape[1], m.shape[2])  # px
    plausible = jumps = 0
    for order in (range(seed_frame, len(m)), range(seed_frame, -1, -1)):  # out from the seed
        last = (cy[seed_frame], cx[seed_frame])
        for t in order:
            if area[t] == 0 or not sized[t]:
                continue
            if np.hypot(cy[t] - last[0], cx[t] - last[1]) > reach:
                jumps += 1
                continue
            last = (cy[t], cx[t])
            plausible += t != seed_frame or order.step == 1  # the seed frame counts once
    empty = int((area == 0).sum())
    return MaskConfidence(frames=len(m), plausible=plausible, empty=empty, jumps=jumps,
                          area=int((~sized & (area > 0)).sum()))  # fmt: skip


@dataclass
class ViewConfidence:
    """One view's figures over the episodes: per object its summed confidence, and the
    (episode, object, confidence) below the rule's ``trusted``."""

    objects: dict[str, MaskConfidence] = field(default_factory=dict)
    untrusted: list[tuple[int, str, float]] = field(default_factory=list)

    def add(self, episode: int, scores: dict[str, MaskConfidence], *,
            rule: ConfidenceRule = DEFAULT_RULE) -> None:  # fmt: skip
        """Add one episode's per-object figures."""
        for name, c in scores.items():
            self.objects[name] = self.objects[name] + c if name in self.objects else c
            if c.confidence < rule.trusted:
                self.untrusted.append((episode, name, round(c.confidence, 3)))
