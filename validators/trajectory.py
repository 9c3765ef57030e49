"""Checks of synthesised retarget trajectories, sampled at the dataset rate (numpy only).

A label set's motion is the approach (EE-delta actions integrated from the EE pose at
frame t, samples p_0..p_T at the dataset's fps) followed by the reference from its
junction r_{k*} on. Per label set:

- ``limits``: speed ``|p_{i+1} - p_i| fps`` over the approach and acceleration
  ``|p_{i+1} - 2 p_i + p_{i-1}| fps^2`` up to and across the junction (``p_{T+1} =
  r_{k*+1}``) within the stated limits (relative tolerance);
- ``continuity``: ``|p_T - r_{k*}|`` below a position tolerance; the angle between the
  approach's last step ``p_T - p_{T-1}`` and the reference tangent
  ``r_{k*+1} - r_{k*-1}`` (for a last step of at least ``min_step``) below the tangent
  tolerance (Hermite) or ``theta_max`` (the line approach meets the reference at an angle
  by construction, bounded by the junction's alignment constraint); the speed jump below
  two samples of the acceleration limit;
- ``saturation``: every arm component of the approach actions within [-1, 1];
- ``workspace``: every approach sample inside the workspace box;
- ``min_distance``: the reference's interaction point at least 3 cm from p_0.

``rrs augment`` runs these checks as its acceptance gate on exactly what it stores
(float32 approach actions, the stored EE poses) with the tolerances it records in
``meta/rain``, so every accepted label set passes them; ``rrs validate`` re-runs them on
the stored data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.actions import ActionSpaceLike, integrate_ee_delta


@dataclass(frozen=True)
class LabelSetTrajectory:
    """One accepted label set's synthesised motion.

    Attributes:
        label: Where it comes from, for messages ("episode 1 frame 30 slot 0").
        start_pose: EE pose at frame t (7,): position (m) + quaternion (x, y, z, w).
        approach_actions: The approach's EE-delta actions (T, A), dataset convention.
        reference_positions: The reference subtask's recorded EE positions (M, 3), m.
        junction_index: k* within the reference.
        interaction_point: The reference's interaction point (3,), m.
        method: Approach method, ``"rrs"`` or ``"linear"``.
    """

    label: str
    start_pose: NDArray[np.float64]
    approach_actions: NDArray[np.float64]
    reference_positions: NDArray[np.float64]
    junction_index: int
    interaction_point: NDArray[np.float64]
    method: str


@dataclass(frozen=True)
class TrajectoryTolerances:
    """What the trajectory checks accept.

    Attributes:
        speed: Speed-norm limit, m/s.
        acceleration: Acceleration-norm limit, m/s^2.
        fps: Dataset rate, Hz.
        workspace_lo: Lower corner of the workspace box (3,), m.
        workspace_hi: Upper corner (3,), m.
        theta_max: Junction alignment angle of the augment run, rad.
        tangent: Largest angle between the last approach step and the reference tangent
            for a Hermite approach, rad (a chord of a tangent-continuous curve at the
            dataset rate deviates by about half the turning over that step).
        position: Largest gap between the approach end and r_{k*}, m.
        relative: Relative slack on the speed and acceleration limits.
        min_distance: Smallest distance from p_0 to the interaction point, m.
        min_step: Shortest last approach step whose direction is judged, m (a step of a
            millimetre, at the controller's tracking error, has no meaningful direction;
            its angle is still reported).
    """

    speed: float
    acceleration: float
    fps: float
    workspace_lo: NDArray[np.float64]
    workspace_hi: NDArray[np.float64]
    theta_max: float = np.pi / 3
    tangent: float = np.radians(15.0)
    position: float = 1e-3
    relative: float = 0.05
    min_distance: float = 0.03
    min_step: float = 2e-3


CHECKS = ("limits", "continuity", "saturation", "workspace", "min_distance")


def approach_samples(traj: LabelSetTrajectory, space: ActionSpaceLike) -> NDArray[np.float64]:
    """Approach positions p_0..p_T (T + 1, 3), m, integrated from the start pose."""
    pose = np.asarray(traj.start_pose, dtype=float)
    actions = np.asarray(traj.approach_actions, dtype=float)[:, :7]
    return integrate_ee_delta(pose[:3], pose[3:], actions, space=space)[0]


def _angle(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na < 1e-12 or nb < 1e-12:
        return 0.0
    return float(np.arccos(np.clip(a @ b / (na * nb), -1.0, 1.0)))


def check_trajectory(
    traj: LabelSetTrajectory, tol: TrajectoryTolerances, space: ActionSpaceLike
) -> dict[str, tuple[float, str]]:
    """Run every check on one label set.

    Returns:
        Check name -> (worst figure, failure message or "" when it passes). Figures: the
        largest limit ratio, the tangent angle (rad), the largest |a|, the largest
        distance outside the workspace (m), the distance to the interaction point (m).
    """
    p = approach_samples(traj, space)
    ref = np.asarray(traj.reference_positions, dtype=float)
    k, fps = traj.junction_index, tol.fps
    ext = np.vstack([p, ref[k + 1 : k + 2]])  # p_0..p_T, r_{k*+1}
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) * fps
    acc = np.linalg.norm(np.diff(ext, n=2, axis=0), axis=1) * fps**2 if len(ext) > 2 else []
    ratio = max(
        float(np.max(speed, initial=0.0)) / tol.speed,
        float(np.max(acc, initial=0.0)) / tol.acceleration,
    )
    out: dict[str, tuple[float, str]] = {}
    out["limits"] = (
        ratio,
        "" if ratio <= 1 + tol.relative else f"{traj.label}: peak {ratio:.2f} x the limit",
    )
    gap = float(np.linalg.norm(p[-1] - ref[k]))
    end = p[-1] - p[-2]  # the last approach step (a chord: the speed changes fast near k*)
    tangent = ref[min(k + 1, len(ref) - 1)] - ref[max(k - 1, 0)]
    angle = _angle(end, tangent)
    jump = abs(float(np.linalg.norm(end)) - float(np.linalg.norm(tangent)) / 2) * fps
    max_angle = tol.tangent if traj.method == "rrs" else tol.theta_max + tol.tangent
    msgs = []
    if gap > tol.position:
        msgs.append(f"junction gap {1000 * gap:.2f} mm")
    if angle > max_angle and float(np.linalg.norm(end)) >= tol.min_step:
        msgs.append(f"tangent angle {np.degrees(angle):.1f} deg > {np.degrees(max_angle):.1f}")
    if jump > 2 * tol.acceleration / fps * (1 + tol.relative):
        msgs.append(f"speed jump {jump:.3f} m/s")
    out["continuity"] = (angle, f"{traj.label}: " + ", ".join(msgs) if msgs else "")
    arm = np.abs(np.asarray(traj.approach_actions, dtype=float)[:, :6])
    peak = float(arm.max(initial=0.0))
    out["saturation"] = (peak, "" if peak <= 1 + 1e-6 else f"{traj.label}: |a| = {peak:.3f}")
    lo, hi = np.asarray(tol.workspace_lo, float), np.asarray(tol.workspace_hi, float)
    outside = float(np.max(np.maximum(lo - p, 0.0) + np.maximum(p - hi, 0.0), initial=0.0))
    out["workspace"] = (
        outside,
        "" if outside <= 0 else f"{traj.label}: {1000 * outside:.1f} mm outside",
    )
    dist = float(np.linalg.norm(np.asarray(traj.interaction_point, float) - p[0]))
    out["min_distance"] = (
        dist,
        ""
        if dist >= tol.min_distance - 1e-9
        else f"{traj.label}: {100 * dist:.1f} cm < {100 * tol.min_distance} cm",
    )
    return out
