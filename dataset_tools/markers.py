"""Episode windows of a bag: the whole bag, or the spans between start and stop markers.

Markers are ``std_msgs/String`` messages placed by their log time. ``start`` (or
``start:<task>``, whose text after the colon becomes the episode's task) opens an
episode, closing one still open; ``stop`` closes it, and a ``stop`` with no episode open
is ignored (a repeated button press). An episode still open at the end of the bag ends
there. Any other text is an error.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import DatasetError


@dataclass(frozen=True)
class Window:
    """A time span of a bag that becomes one episode.

    Attributes:
        start_ns: First time (inclusive), ns.
        end_ns: Last time (inclusive), ns.
        task: Task string from the marker ("" to use the mapping's).
    """

    start_ns: int
    end_ns: int
    task: str = ""


def marker_windows(stamps: NDArray[np.int64], texts: Sequence[str], *, start: str, stop: str,
                   bag_end_ns: int, where: str) -> list[Window]:  # fmt: skip
    """Episode windows from the markers (``stamps`` sorted, ns) of one bag.

    Raises:
        DatasetError: a marker text is neither ``start[:task]`` nor ``stop``, or no
            marker opens an episode.
    """
    windows: list[Window] = []
    open_at: tuple[int, str] | None = None
    for i, (t, raw) in enumerate(zip(stamps.tolist(), texts, strict=True)):
        text = raw.strip()
        head, sep, task = text.partition(":")
        if head.strip() == start and (sep or text == start):
            if open_at is not None:
                windows.append(Window(open_at[0], t - 1, open_at[1]))
            open_at = (t, task.strip())
        elif text == stop:
            if open_at is not None:
                windows.append(Window(open_at[0], t, open_at[1]))
            open_at = None
        else:
            raise DatasetError(f"{where}: marker {i} at {t} ns reads {raw!r}; expected "
                               f"{start!r}, '{start}:<task>' or {stop!r}")  # fmt: skip
    if open_at is not None:
        windows.append(Window(open_at[0], bag_end_ns, open_at[1]))
    if not windows:
        raise DatasetError(f"{where}: no {start!r} marker opens an episode")
    return windows
