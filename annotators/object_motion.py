"""Where each object is in 3-D, frame by frame, from a fixed view, the TCP and the events.

A camera on the hand sees an object from ever-changing poses, so its masks cannot come from
an image template. They can come from geometry: an object lies still until it is grasped,
moves rigidly with the TCP while it is held, and lies still again after its release. What
is needed is its centre before the first grasp (the *anchor*), from the best cue at hand:

1. ``"grasp"``: the TCP position at the object's grasp (it is between the fingers there,
   and the TCP is forward kinematics: mm-accurate);
2. ``"two views"``: the closest point of the ray through the fixed view's mask centroid
   and the ray through the moving view's seed box centre (both at rest frames);
3. ``"table plane"``: the fixed-view ray meeting the plane ``z = table_z + radius`` (the
   plane given, or estimated from the objects placed by 1 and 2);
4. ``"base plane"``: the same with the plane ``z = 0`` of the robot's base, when nothing
   else places any object (a table-mounted arm).

Each anchor keeps a 1-sigma position error (m), used to widen the projected region.
:func:`object_path` turns an anchor and the object's holds into (T, 3) centres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

#: Position error (m) of each anchor kind: the TCP at a grasp is mm-exact but the grasp
#: point is not the object's centre; rays of a 64 px view are ~1.5 cm wide at 1 m.
ANCHOR_ERROR_M = {"grasp": 0.01, "two views": 0.02, "table plane": 0.03, "base plane": 0.04}


@dataclass(frozen=True)
class Anchor:
    """An object's centre (3,) m in the base frame before its first grasp, its radius (m),
    the cue it came from (a key of :data:`ANCHOR_ERROR_M`) and that cue's error (m)."""

    centre: NDArray[np.float64]
    radius: float
    source: str

    @property
    def error(self) -> float:
        """1-sigma position error, m."""
        return ANCHOR_ERROR_M[self.source]


@dataclass(frozen=True)
class Hold:
    """The object is in the hand from ``grasp`` to ``release`` (episode frames; release
    None: to the end of the episode)."""

    grasp: int
    release: int | None


def closest_point(o1: NDArray[np.float64], d1: NDArray[np.float64],
                  o2: NDArray[np.float64], d2: NDArray[np.float64]
                  ) -> NDArray[np.float64] | None:  # fmt: skip
    """Midpoint (3,) of the shortest segment between two rays (unit directions), or None
    when they are near parallel or it lies behind either origin."""
    w = o1 - o2
    b = float(d1 @ d2)
    den = 1.0 - b * b
    if den < 1e-6:
        return None
    s = (b * float(d2 @ w) - float(d1 @ w)) / den
    t = (float(d2 @ w) - b * float(d1 @ w)) / den
    if s <= 0 or t <= 0:
        return None
    return 0.5 * ((o1 + s * d1) + (o2 + t * d2))


def on_plane(origin: NDArray[np.float64], d: NDArray[np.float64],
             z: float) -> NDArray[np.float64] | None:  # fmt: skip
    """Where a ray meets ``z = const`` in front of its origin, or None."""
    if abs(d[2]) < 1e-9:
        return None
    s = (z - origin[2]) / d[2]
    return origin + s * d if s > 0 else None


def object_path(anchor: Anchor, holds: list[Hold], tcp_pos: NDArray[np.float64],
                tcp_quat: NDArray[np.float64]) -> NDArray[np.float64]:  # fmt: skip
    """The object's centre (T, 3) m for every frame of the episode.

    Args:
        anchor: Its centre before the first grasp.
        holds: Its holds in frame order.
        tcp_pos: TCP positions (T, 3) m, base frame.
        tcp_quat: TCP orientations (T, 4) quaternions (x, y, z, w).
    """
    n = len(tcp_pos)
    out = np.empty((n, 3))
    here, t0 = np.asarray(anchor.centre, dtype=float), 0
    rot = Rotation.from_quat(tcp_quat)
    for hold in holds:
        g = min(max(hold.grasp, t0), n - 1)
        r = n if hold.release is None else min(max(hold.release, g), n)
        out[t0:g] = here
        local = rot[g].inv().apply(here - tcp_pos[g])  # the object in the TCP frame
        out[g:r] = rot[g:r].apply(np.tile(local, (r - g, 1))) + tcp_pos[g:r]
        here, t0 = (out[r - 1] if r > g else here), r
    out[t0:] = here
    return out
