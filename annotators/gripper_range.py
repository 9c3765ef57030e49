"""The gripper range events are read against: the robot's, or what the follower shows.

A person at the leader rarely opens the gripper all the way: an SO-101 operator opens to
30-45 of 100 and holds a cube at ~10. Thresholds taken of the nominal 0..100 then miss a
release that opens from 14 to 29. :func:`observed_range` reads the range from the follower
itself: its *open* end is the most open of its plateaus (frames where it rests), a robust
low percentile of their closure; its *closed* end stays the robot's fully closed value
unless the follower rests beyond it. Events (:mod:`annotators.gripper`) are then fractions
of this range; the robot's own range is kept when the observed open end lies within
:data:`SAME_RANGE` of it (sensor noise does not move thresholds), and when the user gives
``--gripper-open``/``--gripper-closed``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.robots import RobotSpec

#: An observed open end within this fraction of the robot's range counts as the robot's.
SAME_RANGE = 0.05
#: Frames a plateau spans, and the largest per-frame change inside it (fraction of range).
PLATEAU_FRAMES, PLATEAU_STEP = 5, 0.005
#: Percentiles of the plateaus' closure taken as the open and closed ends.
OPEN_PERCENTILE, CLOSED_PERCENTILE = 2.0, 98.0
#: Smallest span (fraction of the robot's range) an observed range may have.
MIN_SPAN = 0.2


@dataclass(frozen=True)
class GripperRange:
    """Open and closed gripper values (dataset units) and where they come from.

    Attributes:
        open: The value read as fully open (closure 0).
        closed: The value read as fully closed (closure 1).
        source: ``"observed"`` (the follower's plateaus), ``"robot"`` (the robot's own
            range) or ``"given"`` (``--gripper-open``/``--gripper-closed``).
        seen: The follower's most open and most closed values over the dataset (for
            messages), or ``None``.
    """

    open: float
    closed: float
    source: str
    seen: tuple[float, float] | None = None

    def closure(self, values: NDArray[Any]) -> NDArray[np.float64]:
        """Gripper values (T,) -> closure (T,): 0 at ``open``, 1 at ``closed`` (unclipped)."""
        g = np.asarray(values, dtype=np.float64)
        return (g - self.open) / (self.closed - self.open)

    def to_meta(self) -> dict[str, Any]:
        """The ``gripper_range`` entry of ``meta/rain`` ``label_params``."""
        out: dict[str, Any] = {"open": self.open, "closed": self.closed, "source": self.source}
        if self.seen is not None:
            out["seen"] = list(self.seen)
        return out

    def describe(self) -> str:
        """One phrase for summaries and error messages."""
        seen = "" if self.seen is None else (
            f"the follower's gripper ranged {self.seen[0]:.4g}..{self.seen[1]:.4g}; ")
        return (f"{seen}events are read against open {self.open:.4g} .. closed "
                f"{self.closed:.4g} ({self.source})")  # fmt: skip


def _plateaus(c: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Frames inside a run of ``PLATEAU_FRAMES`` frames that each change by at most
    ``PLATEAU_STEP``."""
    step = np.abs(np.diff(c, prepend=c[:1])) <= PLATEAU_STEP
    n = len(c)
    out = np.zeros(n, bool)
    if n < PLATEAU_FRAMES:
        return out
    win = np.asarray(np.lib.stride_tricks.sliding_window_view(step, PLATEAU_FRAMES).all(axis=1))
    for k in range(PLATEAU_FRAMES):
        out[k : k + len(win)] |= win
    return out


def observed_range(episodes: list[NDArray[Any]], robot: RobotSpec) -> GripperRange:
    """The range the follower's gripper values (one (T,) array per episode) show.

    Falls back to the robot's range when the follower never rests, when its rests span
    less than :data:`MIN_SPAN` of the robot's range (it hardly moves), or when its most
    open rest lies within :data:`SAME_RANGE` of the robot's open value.
    """
    nominal = GripperRange(robot.gripper_open, robot.gripper_closed, "robot")
    closures = [robot.gripper_fraction(e) for e in episodes if len(e)]
    if not closures:
        return nominal
    rest = np.concatenate([c[_plateaus(c)] for c in closures])
    values = np.concatenate([np.asarray(e, dtype=np.float64) for e in episodes])
    seen = (float(values.min()), float(values.max()))
    nominal = GripperRange(nominal.open, nominal.closed, "robot", seen)
    if rest.size == 0:
        return nominal
    lo, hi = (float(np.percentile(rest, q)) for q in (OPEN_PERCENTILE, CLOSED_PERCENTILE))
    if abs(lo) <= SAME_RANGE or hi - lo < MIN_SPAN:  # the robot's, or no motion to go by
        return nominal
    hi = max(1.0, hi)
    span = robot.gripper_closed - robot.gripper_open
    return GripperRange(robot.gripper_open + lo * span, robot.gripper_open + hi * span,
                        "observed", seen)  # fmt: skip
