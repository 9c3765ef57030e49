"""Where the arm is at rest: the stationary holds that delimit interactions.

A frame is *still* when its commanded arm motion is below a tolerance: for EE-delta
actions the norm of the six arm components (action units), for joint-absolute actions the
norm of the change of the joint targets from the previous frame (rad). Demonstrations hold
the arm still while the gripper acts and after an articulated interaction; a subtask ends
with the last frame of that hold (docs/data-contract.md: a subtask ends with the end of its
interaction).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError


@dataclass(frozen=True)
class MotionConfig:
    """Stillness thresholds.

    Attributes:
        still_action: EE-delta arm action norm (action units) below which a frame is still.
        still_joint: Joint-target change norm (rad) below which a frame is still.
        hold_search_s: How long after a gripper event its hold may start (s).
        min_hold_frames: Shortest still run that counts as a hold for ``motion_stop``.
    """

    still_action: float = 1e-3
    still_joint: float = 1e-4
    hold_search_s: float = 0.5
    min_hold_frames: int = 3

    def __post_init__(self) -> None:
        if min(self.still_action, self.still_joint, self.hold_search_s) <= 0:
            raise ConfigError(f"invalid motion config {self}: thresholds must be positive")
        if self.min_hold_frames < 1:
            raise ConfigError(f"min_hold_frames={self.min_hold_frames}: must be >= 1")


def still_frames(
    actions: NDArray[Any], *, kind: str, arm_dims: int, config: MotionConfig = MotionConfig()
) -> NDArray[np.bool_]:
    """(T,) True where the commanded arm motion is below the tolerance.

    Args:
        actions: The episode's actions (T, A).
        kind: ``"ee_delta"`` or ``"joint_absolute"``.
        arm_dims: Number of arm components (6 for EE-delta, the joint count otherwise).
        config: Thresholds.
    """
    a = np.asarray(actions, dtype=np.float64)[:, :arm_dims]
    if kind == "ee_delta":
        return np.linalg.norm(a, axis=1) < config.still_action
    step = np.linalg.norm(np.diff(a, axis=0, prepend=a[:1]), axis=1)
    return step < config.still_joint


def hold_end(still: NDArray[np.bool_], start: int, limit: int) -> int:
    """Last frame of the first still run beginning in ``[start, limit]`` (``start`` if none).

    The run may extend past ``limit``; it stops at the first moving frame.
    """
    t = start
    while t <= limit and not still[t]:
        t += 1
    if t > limit:
        return start
    while t + 1 < len(still) and still[t + 1]:
        t += 1
    return t


def motion_stop(still: NDArray[np.bool_], start: int, limit: int, min_frames: int) -> int | None:
    """First frame of the first hold of ``min_frames`` that follows motion after ``start``.

    Frames still at ``start`` (the tail of a previous hold) do not count. Returns ``None``
    when no hold begins in ``[start, limit]``.
    """
    t = start
    while t <= limit and still[t]:
        t += 1
    while t <= limit:
        if still[t]:
            run = t
            while run < len(still) and still[run]:
                run += 1
            if run - t >= min_frames:
                return t
            t = run
        t += 1
    return None
