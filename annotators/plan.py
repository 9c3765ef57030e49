"""Plan waypoints: N points of the future EE path toward the interaction point.

For frame t of a subtask with interaction frame i (docs/data-contract.md, conventions), waypoint k
(k = 1..N) is the EE position at time ``t + (i - t) k / N``, linearly interpolated between
frames: evenly spaced in time from t (exclusive) to i (inclusive), so the last one is
exactly the interaction point p_g. For t >= i every waypoint is p_g.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dataset_tools.schema import PLAN_POINTS


def plan_waypoints(
    positions: NDArray[np.float64],
    frames: NDArray[np.int64],
    interaction: int,
    *,
    points: int = PLAN_POINTS,
) -> NDArray[np.float64]:
    """Plans (len(frames), N, 3) for episode-local ``frames`` of one subtask.

    Args:
        positions: The episode's EE positions (T, 3), m; ``interaction`` < T.
        frames: Frames of the subtask to label.
        interaction: The subtask's interaction frame.
        points: N.
    """
    pos = np.asarray(positions, dtype=np.float64)
    t = np.asarray(frames, dtype=np.float64)[:, None]
    k = np.arange(1, points + 1, dtype=np.float64)[None, :] / points
    times = np.where(t < interaction, t + (interaction - t) * k, float(interaction))  # (F, N)
    lo = np.floor(times).astype(np.int64)
    hi = np.minimum(lo + 1, interaction)
    w = (times - lo)[..., None]
    out = (1.0 - w) * pos[lo] + w * pos[hi]
    out[:, -1] = pos[interaction]  # exact, not interpolated
    return out
