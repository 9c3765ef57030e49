"""Checks of joint-absolute retarget label sets (the checker's own reading of Eq. 7-10).

A joint-absolute label set's approach is a sequence of joint targets q_1..q_T (URDF
radians here; the dataset stores them in its own units) from the joints q_0 at frame t,
followed by the reference's recorded commands a_{k*}, a_{k*+1}, ... Per label set:

- ``joint_limits``: every approach target inside the URDF's position limits; joint
  speeds ``|q_{i+1} - q_i| fps`` (over the approach and into a_{k*}) within the velocity
  limits and accelerations within the acceleration limits (relative tolerance);
- ``joint_continuity``: the last approach target equals the reference's recorded command
  a_{k*-1} (so the chunk continues the recorded command stream), within ``joint_gap``;
- ``ik_residual``: FK of every approach target lies on the Cartesian approach (Hermite of
  Eq. 8-9 from the EE at t to the junction with the reference tangent there, or the
  straight line), re-derived here, within ``ik_residual`` m;
- ``reaches``: FK of the last approach target is the reference's junction pose within
  ``reach`` m.

The reference's poses are where its recorded commands put the EE: c_k = FK(a_{k-1})
(for a follower that tracks its commands, the measured poses; a leader arm runs ahead).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

JOINT_CHECKS = ("joint_limits", "joint_continuity", "ik_residual", "reaches")


@dataclass(frozen=True)
class JointTolerances:
    """What the joint checks accept.

    Attributes:
        lower: Position lower limits (n,), rad.
        upper: Position upper limits (n,), rad.
        velocity: Velocity limits (n,), rad/s.
        acceleration: Acceleration limits (n,), rad/s^2.
        fps: Dataset rate, Hz.
        relative: Relative slack on velocity and acceleration.
        joint_gap: Largest |q_T - a_{k*-1}|, rad.
        ik_residual: Largest distance of FK(q_i) from the Cartesian approach, m.
        reach: Largest distance of FK(q_T) from the junction pose c_{k*}, m.
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    fps: float
    relative: float = 0.05
    joint_gap: float = 1e-4
    ik_residual: float = 5e-3
    reach: float = 1e-3


@dataclass(frozen=True)
class JointLabelSet:
    """One joint-absolute label set, every joint value in URDF radians.

    Attributes:
        label: Its address, for messages.
        start_joints: q_0, the joints at frame t (n,).
        approach: Approach targets q_1..q_T (T, n).
        recorded: The reference's joints q^c_{k*-1}, q^c_{k*}, q^c_{k*+1}, ... (R >= 3, n)
            whose FK are the poses c: the recorded commands a_{k*-2}, a_{k*-1}, a_{k*}, ...
            (the first: the measured joints at the reference's start when k* = 1).
        start_position: EE position at t (3,), m.
        method: ``"rrs"`` (Hermite) or ``"linear"``.
    """

    label: str
    start_joints: NDArray[np.float64]
    approach: NDArray[np.float64]
    recorded: NDArray[np.float64]
    start_position: NDArray[np.float64]
    method: str


def approach_curve(
    x0: NDArray[np.float64],
    r: NDArray[np.float64],
    tangent: NDArray[np.float64],
    method: str,
    samples: int = 400,
) -> NDArray[np.float64]:
    """The Cartesian approach x0 -> r (samples, 3), m: Eq. 8-9 Hermite or the line."""
    u = np.linspace(0.0, 1.0, samples)[:, None]
    x0, r = np.asarray(x0, float), np.asarray(r, float)
    if method != "rrs":
        return (1 - u) * x0 + u * r
    t = np.asarray(tangent, float)
    t = t / max(float(np.linalg.norm(t)), 1e-12)
    length = float(np.linalg.norm(r - x0))
    h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
    h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
    return np.asarray(h00 * x0 + h10 * (r - x0) + h01 * r + h11 * length * t)


def check_joint_label_set(
    ls: JointLabelSet,
    tol: JointTolerances,
    fk: Callable[[NDArray[np.float64]], NDArray[np.float64]],
) -> dict[str, tuple[float, str]]:
    """Run every joint check on one label set.

    Args:
        ls: The label set.
        tol: Tolerances.
        fk: Callable q (n,) rad -> EE position (3,) m (forward kinematics of the arm).

    Returns:
        Check name -> (worst figure, failure message or ""). Figures: the largest limit
        ratio, the junction gap (rad), the largest IK residual (m), the reach gap (m).
    """
    q = np.vstack([ls.start_joints, ls.approach, ls.recorded[2:3]])
    lo, hi = np.asarray(tol.lower, float), np.asarray(tol.upper, float)
    outside = float(np.max(np.maximum(lo - ls.approach, 0) + np.maximum(ls.approach - hi, 0)))
    vel = np.abs(np.diff(q, axis=0)) * tol.fps
    acc = np.abs(np.diff(q, n=2, axis=0)) * tol.fps**2
    rv, ra = vel / tol.velocity, acc / tol.acceleration
    ratio = max(float(np.max(rv, initial=0.0)), float(np.max(ra, initial=0.0)))
    worst = rv if float(np.max(rv, initial=0.0)) >= float(np.max(ra, initial=0.0)) else ra
    step, joint = np.unravel_index(int(np.argmax(worst)), worst.shape) if worst.size else (0, 0)
    what = "velocity" if worst is rv else "acceleration"
    out: dict[str, tuple[float, str]] = {}
    msgs = [f"{outside:.4f} rad outside the joint limits"] if outside > 1e-9 else []
    if ratio > 1 + tol.relative:
        msgs.append(
            f"peak {ratio:.2f} x the joint {what} limit (joint {int(joint)}, step "
            f"{int(step)} of {len(ls.approach)})"
        )
    out["joint_limits"] = (ratio, f"{ls.label}: " + ", ".join(msgs) if msgs else "")
    gap = float(np.max(np.abs(ls.approach[-1] - ls.recorded[1])))
    out["joint_continuity"] = (
        gap,
        f"{ls.label}: last approach target {gap:.2e} rad from the recorded command a_(k*-1)"
        if gap > tol.joint_gap
        else "",
    )
    c_prev, junction, c_next = (np.asarray(fk(q), float) for q in ls.recorded[:3])
    curve = approach_curve(ls.start_position, junction, c_next - c_prev, ls.method)
    ee = np.array([fk(qi) for qi in ls.approach]).reshape(-1, 3)
    resid = np.min(np.linalg.norm(ee[:, None] - curve[None], axis=2), axis=1) if len(ee) else []
    worst = float(np.max(resid, initial=0.0))
    out["ik_residual"] = (
        worst,
        f"{ls.label}: FK of the approach is {1000 * worst:.1f} mm off the Cartesian approach"
        if worst > tol.ik_residual
        else "",
    )
    end = np.asarray(fk(ls.approach[-1]), float)
    miss = float(np.linalg.norm(end - junction))
    out["reaches"] = (
        miss,
        f"{ls.label}: FK of the chunk misses the reference's junction by {1000 * miss:.2f} mm"
        if miss > tol.reach
        else "",
    )
    return out
