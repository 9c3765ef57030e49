"""What an input check reports: a :class:`Problem`, and the tolerances the checks share."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["TIMESTAMP_TOL_S", "Problem"]

#: Largest deviation of a timestamp step from 1/fps, s (lerobot's own tolerance).
TIMESTAMP_TOL_S = 1e-4


@dataclass(frozen=True)
class Problem:
    """One failed input check: ``check`` is the check's name, ``message`` names the place."""

    check: str
    message: str
