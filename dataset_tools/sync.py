"""Synchronising recorded streams onto the frames of a reference camera.

Times are integer nanoseconds. The frames follow the reference camera at the dataset
rate: starting from its first image in the window, the next frame is the reference image
nearest to (last frame + one period); a slot with no reference image within the
tolerance is dropped and counted, and the search goes on one period later. Re-anchoring
on each matched image keeps the frames on the camera's own clock, so a camera running
at 29.97 Hz against ``fps: 30`` loses no frames to drift. Other cameras take their image
nearest to the frame's time within their tolerance; joint states, the gripper and the EE
pose are interpolated at the frame's time (linearly; the orientation by slerp) when
messages bracket it no further apart than a maximum gap.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from rrs.core.orientation import slerp_pairs

NS = 1_000_000_000


def reference_frames(stamps: NDArray[np.int64], *, start_ns: int, end_ns: int,
                     period_ns: int, tol_ns: int) -> tuple[NDArray[np.int64], int]:  # fmt: skip
    """Indices of the reference images that become frames, and the dropped slot count.

    Args:
        stamps: (M,) sorted reference image times, ns.
        start_ns: First time of the episode window (inclusive), ns.
        end_ns: Last time of the window (inclusive), ns.
        period_ns: Frame period, ns.
        tol_ns: Largest distance between a slot and its image, ns.

    Returns:
        (N,) increasing indices into ``stamps``, and the number of slots left empty.
    """
    lo = int(np.searchsorted(stamps, start_ns, side="left"))
    hi = int(np.searchsorted(stamps, end_ns, side="right"))
    if hi <= lo:
        return np.zeros(0, np.int64), 0
    chosen, dropped = [lo], 0
    target = int(stamps[lo]) + period_ns
    last_t = int(stamps[hi - 1])
    while target <= last_t + tol_ns:
        k = int(np.searchsorted(stamps, target))
        cands = [j for j in (k - 1, k) if chosen[-1] < j < hi]
        j = min(cands, key=lambda c: abs(int(stamps[c]) - target)) if cands else -1
        if j >= 0 and abs(int(stamps[j]) - target) <= tol_ns:
            chosen.append(j)
            target = int(stamps[j]) + period_ns
        else:
            dropped += 1
            target += period_ns
    return np.asarray(chosen, np.int64), dropped


def nearest_within(stamps: NDArray[np.int64], query: NDArray[np.int64], tol_ns: int
                   ) -> NDArray[np.int64]:  # fmt: skip
    """(N,) index of the stamp nearest each query time, or -1 when none is within ``tol_ns``."""
    query = np.asarray(query, np.int64)
    if stamps.size == 0:
        return np.full(query.shape, -1, np.int64)
    k = np.clip(np.searchsorted(stamps, query), 1, max(stamps.size - 1, 1))
    left = np.clip(k - 1, 0, stamps.size - 1)
    right = np.clip(k, 0, stamps.size - 1)
    pick = np.where(np.abs(stamps[right] - query) < np.abs(query - stamps[left]), right, left)
    return np.where(np.abs(stamps[pick] - query) <= tol_ns, pick, -1).astype(np.int64)


def _bracket(stamps: NDArray[np.int64], query: NDArray[np.int64], max_gap_ns: int
             ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64],
                        NDArray[np.bool_]]:  # fmt: skip
    n = stamps.size
    if n == 0:
        z = np.zeros(query.shape, np.int64)
        return z, z, np.zeros(query.shape), np.zeros(query.shape, bool)
    left = np.clip(np.searchsorted(stamps, query, side="right") - 1, 0, max(n - 2, 0))
    right = np.minimum(left + 1, n - 1)
    sl, sr = stamps[left], stamps[right]
    gap = sr - sl
    w = np.where(gap > 0, (query - sl) / np.maximum(gap, 1), 0.0)
    ok = (sl <= query) & (query <= sr) & (gap <= max_gap_ns)
    return left, right, np.clip(w, 0.0, 1.0), ok


def interpolate(stamps: NDArray[np.int64], values: NDArray[np.float64],
                query: NDArray[np.int64], max_gap_ns: int
                ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:  # fmt: skip
    """Linear interpolation of (M, D) ``values`` at (N,) ``query`` times.

    Returns:
        (N, D) values and (N,) flags: True where two messages at most ``max_gap_ns``
        apart bracket the query (a query equal to a stamp needs no partner).
    """
    query = np.asarray(query, np.int64)
    left, right, w, ok = _bracket(stamps, query, max_gap_ns)
    if stamps.size == 0:
        return np.zeros((query.size, values.shape[1] if values.ndim == 2 else 0)), ok
    out = values[left] + w[:, None] * (values[right] - values[left])
    return out, ok | (stamps[left] == query) | (stamps[right] == query)


def interpolate_pose(stamps: NDArray[np.int64], poses: NDArray[np.float64],
                     query: NDArray[np.int64], max_gap_ns: int
                     ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:  # fmt: skip
    """(N, 7) poses (position m, quaternion x, y, z, w with w >= 0) at ``query`` times.

    Position is interpolated linearly, orientation by slerp between the bracketing
    messages; the flags are as in :func:`interpolate`.
    """
    pos, ok = interpolate(stamps, poses[:, :3], query, max_gap_ns)
    if stamps.size == 0:
        return np.zeros((np.size(query), 7)), ok
    left, right, w, _ = _bracket(stamps, np.asarray(query, np.int64), max_gap_ns)
    quat = slerp_pairs(poses[left, 3:], poses[right, 3:], w)
    return np.concatenate([pos, quat], axis=1), ok
