"""Gripper events read from the follower's gripper state, relative to its open/closed range.

The follower's gripper value ``g`` (the robot's own units: finger width in m for the Panda,
0..100 for an SO-101) becomes the closure ``c = (g - open) / (closed - open)``: 0 fully
open, 1 fully closed (:meth:`rrs.core.robots.RobotSpec.gripper_fraction`). Every threshold is a
fraction of that range, so no threshold is in metres:

- a frame *moves* when ``|c[t] - c[t-1]| > move_fraction``; runs of moving frames in one
  direction, joined across pauses of at most ``gap_frames``, whose net change reaches
  ``event_fraction`` are a close or an open (one jitter step, or a slow drift, is not);
- a closing run that stops within ``event_fraction`` of open is the gripper settling onto
  its open rest (a person's part-way opening read from a fully open start), not a close;
- a close's frame is where the follower *stops closing* (the last moving frame of the run:
  the jaws have met the object or each other); it *holds* when the closure there, or
  ``settle_frames`` later if the next event is further away, is at most
  ``1 - held_margin``: the jaws stopped on something;
- a close in stages (a person closes part way, pauses, then closes on the object) is one
  close: a further closing run before the next open, with the arm at rest from the end of
  the one before (the object has not moved with the hand yet), moves the close's frame to
  where that stage stops: the grasp is the end of the close that ends in the hold;
- an open's frame is where the follower *starts opening* (the first moving frame).

The leader's command (the last ``action`` component, read with the action space's
``gripper_open``/``gripper_closed``) leads the follower by a few frames; it is used only
when the state has no gripper component (:func:`command_events`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError


class EventKind(enum.Enum):
    """Direction of a gripper event."""

    CLOSE = "close"
    OPEN = "open"


@dataclass(frozen=True)
class GripperEvent:
    """One close or open of the gripper.

    Attributes:
        kind: Close or open.
        frame: Episode-local frame: where the follower stops closing (close) or starts
            opening (open); for command events, the first frame with the new command.
        held: For a close, whether the jaws stopped on an object (``None``: no follower
            signal, unknown); ``False`` for an open.
    """

    kind: EventKind
    frame: int
    held: bool | None


@dataclass(frozen=True)
class GripperConfig:
    """How gripper events are read; every value is a fraction of the open..closed range.

    Attributes:
        event_fraction: Net change of one close/open run (default 0.15 of the range).
        move_fraction: Per-frame change above which the gripper moves (default 0.01).
        held_margin: A close stopping at least this short of fully closed holds an object
            (default 0.05: 4 mm of the Panda's 80 mm, 5 of an SO-101's 100).
        settle_frames: Frames after a close at which holding is judged.
        gap_frames: Longest pause inside one run (frames).
    """

    event_fraction: float = 0.15
    move_fraction: float = 0.01
    held_margin: float = 0.05
    settle_frames: int = 10
    gap_frames: int = 2

    def __post_init__(self) -> None:
        fr = (self.event_fraction, self.move_fraction, self.held_margin)
        if not all(0.0 < f < 1.0 for f in fr) or self.move_fraction >= self.event_fraction:
            raise ConfigError(
                f"invalid gripper config {self}: fractions of the open..closed range must lie "
                "in (0, 1), with move_fraction < event_fraction"
            )
        if self.settle_frames < 1 or self.gap_frames < 0:
            raise ConfigError(f"invalid gripper config {self}: settle_frames >= 1, gap_frames >= 0")


def _runs(c: NDArray[np.float64], config: GripperConfig) -> list[tuple[int, int, int]]:
    """Runs ``(sign, first, last)`` of moving frames (frame t moves when c[t] - c[t-1] does)."""
    d = np.diff(c, prepend=c[:1])
    sign = np.where(d > config.move_fraction, 1, np.where(d < -config.move_fraction, -1, 0))
    runs: list[list[int]] = []
    for t in np.flatnonzero(sign).tolist():
        s = int(sign[t])
        if runs and runs[-1][0] == s and t - runs[-1][2] <= config.gap_frames + 1:
            runs[-1][2] = t
        else:
            runs.append([s, t, t])
    out = []
    for s, a, b in runs:
        if abs(c[b] - c[a - 1]) >= config.event_fraction:
            out.append((s, a, b))
    return out


def follower_events(
    closure: NDArray[Any], *, config: GripperConfig = GripperConfig(),
    still: NDArray[np.bool_] | None = None,
) -> list[GripperEvent]:  # fmt: skip
    """Close and open events of one episode from the follower's closure.

    Args:
        closure: (T,) closure per frame, 0 open .. 1 closed (may overshoot slightly).
        config: Thresholds (fractions of the range).
        still: (T,) arm-at-rest flags; a closing run after a close is a later stage of it
            when the arm rests from that close's end to the run's start (``None``: never).

    Returns:
        Events in frame order: staged closes are one close, at the end of the last stage;
        any other close while closed (squeezing) and open while open are merged away.
    """
    c = np.asarray(closure, dtype=np.float64)
    runs = _runs(c, config)
    events: list[GripperEvent] = []
    closed = bool(runs) and runs[0][0] < 0  # an episode whose first move opens began closed
    for i, (s, a, _) in enumerate(runs):
        if s > 0 and c[runs[i][2]] < config.event_fraction:
            continue  # settling onto the open rest from beyond it: no close
        if s > 0 and not closed:
            events.append(_close(c, runs, i, config))
            closed = True
        elif s > 0 and still is not None and events and events[-1].kind is EventKind.CLOSE \
                and still[events[-1].frame : a].all():  # fmt: skip
            events[-1] = _close(c, runs, i, config)  # a later stage of the same close
        elif s < 0 and closed:
            events.append(GripperEvent(EventKind.OPEN, a, False))
            closed = False
    return events


def _close(c: NDArray[np.float64], runs: list[tuple[int, int, int]], i: int,
           config: GripperConfig) -> GripperEvent:  # fmt: skip
    """The close ending at run ``i``: where it stops, and whether the jaws hold there."""
    b = runs[i][2]
    nxt = runs[i + 1][1] - 1 if i + 1 < len(runs) else len(c) - 1
    judge = c[max(b, min(b + config.settle_frames, nxt))]
    return GripperEvent(EventKind.CLOSE, b, bool(judge <= 1.0 - config.held_margin))


def command_events(actions: NDArray[Any], *, open_value: float, closed_value: float
                   ) -> list[GripperEvent]:  # fmt: skip
    """Events from the commanded gripper (last ``action`` component): past the midpoint
    towards ``closed_value`` is closed. ``held`` is unknown (``None``)."""
    g = np.asarray(actions, dtype=np.float64)[:, -1]
    mid = 0.5 * (open_value + closed_value)
    closed = g > mid if closed_value > open_value else g < mid
    frames = (np.flatnonzero(closed[1:] != closed[:-1]) + 1).tolist()
    return [
        GripperEvent(EventKind.CLOSE, f, None)
        if closed[f]
        else GripperEvent(EventKind.OPEN, f, False)
        for f in frames
    ]
