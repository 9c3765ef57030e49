"""Action conversion in the dataset's convention (docs/data-contract.md, conventions).

EE-delta (LIBERO): ``a_k = (dp / pos_scale, drot / rot_scale, gripper)`` with
``dp = p_{k+1} - p_k`` and ``drot`` the axis-angle of ``R_{k+1} R_k^T``, both in the base
frame; ``|a| <= 1`` on the six arm components. Components beyond 1 are *reported* in a
:class:`Saturation`, never clipped here. Joint-absolute: ``a_k = (q_{k+1}, gripper)``,
the joint target of the next sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core.errors import ConfigError
from rrs.core.orientation import relative_rotvec


class ActionSpaceLike(Protocol):
    """What the conversion reads from an action-space description.

    ``dataset_tools.rain_meta.ActionSpace`` satisfies it.
    """

    @property
    def pos_scale(self) -> float: ...
    @property
    def rot_scale(self) -> float: ...
    @property
    def gripper_open(self) -> float: ...
    @property
    def gripper_closed(self) -> float: ...


@dataclass(frozen=True)
class Saturation:
    """Arm components of EE-delta actions beyond the unit box.

    Attributes:
        steps: Indices of actions with some ``|a_j| > 1`` (j < 6), shape (s,).
        max_abs: Largest ``|a_j|`` over the six arm components.
    """

    steps: NDArray[np.int64]
    max_abs: float

    @property
    def saturated(self) -> bool:
        """Whether any action leaves the unit box."""
        return bool(self.steps.size)


@dataclass(frozen=True)
class EEDeltaActions:
    """EE-delta actions and their saturation report.

    Attributes:
        actions: Shape (T, 7): dpos / pos_scale (3), drot / rot_scale (3), gripper; unclipped.
        saturation: Which actions leave the unit box.
    """

    actions: NDArray[np.float64]
    saturation: Saturation


def gripper_command(holding: bool, space: ActionSpaceLike) -> float:
    """The gripper action value that keeps the hand as it is (closed when holding)."""
    return float(space.gripper_closed if holding else space.gripper_open)


def saturation_of(actions: NDArray[np.float64], *, limit: float = 1.0) -> Saturation:
    """Saturation report of EE-delta actions (T, 7): arm components beyond ``limit``."""
    arm = np.abs(np.asarray(actions, dtype=float)[:, :6])
    steps = np.flatnonzero(np.any(arm > limit + 1e-12, axis=1)).astype(np.int64)
    return Saturation(steps, float(arm.max()) if arm.size else 0.0)


def ee_delta_actions(
    positions: NDArray[np.float64],
    quats: NDArray[np.float64],
    gripper: float | NDArray[np.float64],
    *,
    space: ActionSpaceLike,
) -> EEDeltaActions:
    """EE-delta actions moving along sampled poses.

    Args:
        positions: EE positions, shape (T + 1, 3), m, base frame.
        quats: EE orientations, shape (T + 1, 4), (x, y, z, w), base frame.
        gripper: Gripper action value(s), scalar or shape (T,), in the dataset's convention.
        space: Scales of the action space.

    Returns:
        The actions, shape (T, 7), unclipped, with their saturation report.
    """
    p, q = np.asarray(positions, dtype=float), np.asarray(quats, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or q.shape != (len(p), 4) or len(p) < 1:
        raise ConfigError(f"positions (T+1, 3) and quats (T+1, 4) expected: {p.shape}, {q.shape}")
    if not (space.pos_scale > 0 and space.rot_scale > 0):
        raise ConfigError(f"action scales must be positive: {space}")
    drot = relative_rotvec(q[:-1], q[1:])
    out = np.empty((len(p) - 1, 7))
    out[:, :3] = np.diff(p, axis=0) / space.pos_scale
    out[:, 3:6] = drot / space.rot_scale
    out[:, 6] = gripper
    return EEDeltaActions(out, saturation_of(out))


def integrate_ee_delta(
    position: NDArray[np.float64],
    quat: NDArray[np.float64],
    actions: NDArray[np.float64],
    *,
    space: ActionSpaceLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Poses reached by applying EE-delta actions (T, 7) from a start pose (inverse of above).

    Returns:
        Positions (T + 1, 3) and quaternions (T + 1, 4), (x, y, z, w).
    """
    a = np.asarray(actions, dtype=float)
    pos = np.vstack([position, position + np.cumsum(a[:, :3] * space.pos_scale, axis=0)])
    r = Rotation.from_quat(quat)
    quats = [r.as_quat()]
    for w in a[:, 3:6] * space.rot_scale:
        r = Rotation.from_rotvec(w) * r
        quats.append(r.as_quat())
    return pos, np.asarray(quats)


def joint_absolute_actions(
    joints: NDArray[np.float64], gripper: float | NDArray[np.float64]
) -> NDArray[np.float64]:
    """Joint-absolute actions ``(q_{k+1}, gripper)`` along samples (T + 1, n): shape (T, n + 1)."""
    q = np.asarray(joints, dtype=float)
    if q.ndim != 2 or len(q) < 1:
        raise ConfigError(f"joints must have shape (T+1, n), got {q.shape}")
    out = np.empty((len(q) - 1, q.shape[1] + 1))
    out[:, :-1] = q[1:]
    out[:, -1] = gripper
    return out
