"""Gripper events: where the gripper is commanded to close or open, and whether it then holds.

The command is the last component of ``action`` (both EE-delta and joint-absolute actions
end with it), read with the dataset's convention (``gripper_open`` / ``gripper_closed``,
LIBERO: -1 open, +1 closed): a value past the midpoint towards ``gripper_closed`` means
closed. When the command never changes, events come from the gripper width in
``observation.state`` instead (a drop or rise of at least ``width_step`` in one frame).

A close *holds* an object when the width, ``settle_frames`` after the event (or just before
the next event), is still above ``held_min_width``: the fingers stopped on something.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import ActionSpace
from rrs.errors import ConfigError


class EventKind(enum.Enum):
    """Direction of a gripper event."""

    CLOSE = "close"
    OPEN = "open"


@dataclass(frozen=True)
class GripperEvent:
    """One change of the gripper command.

    Attributes:
        kind: Close or open.
        frame: First frame with the new command (episode-local).
        held: For a close, whether the fingers stopped on an object (``None``: no width
            signal, unknown); ``False`` for an open.
    """

    kind: EventKind
    frame: int
    held: bool | None


@dataclass(frozen=True)
class GripperConfig:
    """How gripper events are read.

    Attributes:
        held_min_width: Width (m) above which a closed gripper holds an object.
        settle_frames: Frames after a close at which the width is judged.
        width_step: Width change (m) in one frame that counts as an event when the
            command carries none.
    """

    held_min_width: float = 0.004
    settle_frames: int = 10
    width_step: float = 0.004

    def __post_init__(self) -> None:
        if self.held_min_width < 0 or self.width_step <= 0 or self.settle_frames < 1:
            raise ConfigError(
                f"invalid gripper config {self}: widths must be positive (m) and settle_frames >= 1"
            )


def width_columns(state_names: list[str] | None) -> list[int]:
    """Indices of the state components that give the gripper width (names with gripper/finger)."""
    if not state_names:
        return []
    return [i for i, n in enumerate(state_names) if "gripper" in n or "finger" in n]


def commanded_closed(actions: NDArray[Any], space: ActionSpace) -> NDArray[np.bool_]:
    """(T,) True where the last action component commands a closed gripper."""
    g = np.asarray(actions, dtype=np.float64)[:, -1]
    mid = 0.5 * (space.gripper_open + space.gripper_closed)
    return g > mid if space.gripper_closed > space.gripper_open else g < mid


def _width_closed(width: NDArray[np.float64], step: float) -> NDArray[np.bool_]:
    closed = np.zeros(len(width), dtype=bool)
    state = False
    for t in range(1, len(width)):
        d = width[t] - width[t - 1]
        if d <= -step:
            state = True
        elif d >= step:
            state = False
        # the command precedes the motion it causes by one frame
        closed[t - 1] = state
    closed[-1] = state
    return closed


def gripper_events(
    actions: NDArray[Any],
    width: NDArray[Any] | None,
    *,
    space: ActionSpace,
    config: GripperConfig = GripperConfig(),
) -> list[GripperEvent]:
    """The close and open events of one episode.

    Args:
        actions: The episode's ``action`` (T, A); the last component is the gripper command.
        width: Gripper width per frame (T,), m, or ``None`` when the state has none.
        space: The dataset's action convention.
        config: Thresholds.
    """
    closed = commanded_closed(actions, space)
    w = None if width is None else np.asarray(width, dtype=np.float64)
    if w is not None and not np.any(closed != closed[0]):
        closed = _width_closed(w, config.width_step)
    frames = (np.flatnonzero(closed[1:] != closed[:-1]) + 1).tolist()
    events = []
    for i, f in enumerate(frames):
        if not closed[f]:
            events.append(GripperEvent(EventKind.OPEN, f, False))
            continue
        held: bool | None = None
        if w is not None:
            nxt = frames[i + 1] - 1 if i + 1 < len(frames) else len(w) - 1
            held = bool(w[min(f + config.settle_frames, nxt)] > config.held_min_width)
        events.append(GripperEvent(EventKind.CLOSE, f, held))
    return events
