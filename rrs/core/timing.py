"""TOPP-RA time parameterisation of geometric paths, resampled at a fixed rate.

A path given as waypoints (Cartesian (N, 3) or joint space (N, n)) is splined, timed
time-optimally by toppra (seidel solver) under velocity and acceleration limits with
prescribed start and end speeds, stretched to a whole number of sampling periods
(start and end speeds kept, see :mod:`rrs.core._topp`) and sampled at ``fps``. toppra's
limits hold at its gridpoints only, so the result is checked densely and, on overshoot,
the offending limit is shrunk by the overshoot ratio and the path re-solved.

Speeds are path speeds ``|dp/dt|``: m/s for Cartesian paths, the norm of the joint
velocity vector (rad/s) for joint paths. Cartesian limits are a speed norm and an
acceleration norm (imposed in toppra through a 26-face polytope inscribed in the
ball, checked as a norm); joint limits are per joint.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core import timing_compiled, topp_ra
from rrs.core._jit import HAVE_NUMBA
from rrs.core._optional import require
from rrs.core._topp import (
    ACCEL_NORMALS,
    INSCRIBE,
    Curve,
    TimeLaw,
    chord_parameter,
    curve_path,
    make_accel_norm_constraint,
    make_speed_norm_constraint,
    seidel_toppra,
)
from rrs.core.cubic_spline import SplinePath
from rrs.core.dense_check import Piecewise
from rrs.core.errors import ConfigError, choice_error
from rrs.core.topp_rows import StageRows, joint_box_rows, speed_accel_norm_rows

#: TOPP-RA implementations (:attr:`TimingConfig.solver`).
SOLVERS: tuple[str, ...] = ("auto", "toppra", "numba")


class TimingStatus(enum.Enum):
    """Outcome of a time parameterisation."""

    OK = "ok"
    DEGENERATE_PATH = "degenerate_path"  # fewer than 2 distinct waypoints
    INFEASIBLE = "infeasible"  # toppra found no parameterisation (start/end speeds, limits)
    LIMITS_EXCEEDED = "limits_exceeded"  # dense check still fails after the shrink budget


@dataclass(frozen=True)
class CartesianLimits:
    """Limits of an EE position path: speed norm (m/s) and acceleration norm (m/s^2)."""

    speed: float
    acceleration: float

    def __post_init__(self) -> None:
        if not (self.speed > 0 and self.acceleration > 0):
            raise ConfigError(f"Cartesian limits must be positive, got {self}")


@dataclass(frozen=True)
class JointLimitsVA:
    """Per-joint limits of a joint path: velocity (n,) rad/s and acceleration (n,) rad/s^2."""

    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]

    def __post_init__(self) -> None:
        v, a = np.asarray(self.velocity), np.asarray(self.acceleration)
        if v.shape != a.shape or v.ndim != 1 or not (np.all(v > 0) and np.all(a > 0)):
            raise ConfigError("joint velocity/acceleration limits: equal (n,) shapes, all > 0")


@dataclass(frozen=True)
class TimingConfig:
    """Options of the timing.

    Attributes:
        grid_points: toppra gridpoints, evenly spaced in chord length.
        tolerance: Relative overshoot the dense check accepts.
        check_factor: Dense-check samples per output sample (at least 64 samples).
        max_resolves: Shrink-and-resolve budget.
        solver: ``"toppra"`` (toppra's seidel solver, the reference), ``"numba"``
            (:mod:`rrs.core.topp_ra`: the same algorithm on the same grid and rows,
            compiled; equal path velocities up to rounding and the same verdicts, checked
            against toppra in the tests; it needs no toppra) or ``"auto"``: ``"numba"``,
            or ``"toppra"`` where numba is not installed.
    """

    grid_points: int = 20
    tolerance: float = 1e-3
    check_factor: int = 8
    max_resolves: int = 6
    solver: str = "auto"

    def __post_init__(self) -> None:
        if self.grid_points < 2 or self.tolerance < 0 or self.check_factor < 1:
            raise ConfigError(f"invalid TimingConfig: {self}")
        if self.solver not in SOLVERS:
            raise choice_error("TimingConfig.solver", self.solver, SOLVERS)


@dataclass(frozen=True)
class TimedPath:
    """A timed, resampled path.

    Attributes:
        status: Outcome; the arrays are empty (shape (0, dof)) unless OK.
        reason: Human-readable explanation when not OK.
        times: Sample times k / fps, shape (T + 1,), s.
        positions: Samples, shape (T + 1, dof); first and last equal the end waypoints.
        velocities: Shape (T + 1, dof), units/s.
        accelerations: Shape (T + 1, dof), units/s^2.
        path_s: Path parameter of each sample, shape (T + 1,): chord length for waypoint
            paths, the curve's own parameter for :func:`time_cartesian_curve`.
        waypoint_s: Path parameter of each input waypoint, shape (N,).
        duration: T / fps, s.
        resolves: Shrink-and-resolve rounds used.
        peak_ratio: Largest (velocity, acceleration) over limit ratio in the dense check.
    """

    status: TimingStatus
    reason: str
    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    accelerations: NDArray[np.float64]
    path_s: NDArray[np.float64]
    waypoint_s: NDArray[np.float64]
    duration: float
    resolves: int
    peak_ratio: tuple[float, float]

    @property
    def ok(self) -> bool:
        """Whether the timing succeeded."""
        return self.status is TimingStatus.OK


def _fail(status: TimingStatus, reason: str, dof: int, ws: NDArray[np.float64],
          rounds: int = 0, peak: tuple[float, float] = (0.0, 0.0)) -> TimedPath:  # fmt: skip
    e = np.zeros((0, dof))
    return TimedPath(status, reason, np.zeros(0), e, e, e, np.zeros(0), ws, 0.0, rounds, peak)


def _check_waypoints(waypoints: NDArray[np.float64], dof: int | None) -> NDArray[np.float64]:
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or (dof is not None and w.shape[1] != dof) or not np.isfinite(w).all():
        raise ConfigError(f"waypoints must be a finite (N, {dof or 'n'}) array, got {w.shape}")
    return w


def _ratios(vel: NDArray[np.float64], acc: NDArray[np.float64], vlim: NDArray[np.float64],
            alim: NDArray[np.float64], cartesian: bool) -> tuple[float, float]:  # fmt: skip
    if cartesian:
        return float(np.max(np.linalg.norm(vel, axis=1)) / vlim[0]), float(
            np.max(np.linalg.norm(acc, axis=1)) / alim[0]
        )
    return float(np.max(np.abs(vel) / vlim)), float(np.max(np.abs(acc) / alim))


def _solver(config: TimingConfig) -> str:
    """The TOPP-RA implementation that times this path (``auto`` resolved)."""
    if config.solver != "auto":
        return config.solver
    return "numba" if HAVE_NUMBA else "toppra"


def _explain(v0: float, v1: float, top: float | None) -> str:
    """Why the timing failed: the start speed, or the end speed beyond the reachable ``top``."""
    if top is None:
        return f"no feasible motion from the start speed {v0:.3g}/s under the limits"
    return f"end speed {v1:.3g}/s is not reachable: at most {top:.3g}/s under the limits"


def _diagnose(inst: Any, v0: float, v1: float, d_ends: NDArray[np.float64]) -> str:
    """toppra's explanation: its reachable sets from the start speed."""
    reach = inst.compute_reachable_sets(v0 / d_ends[0], v0 / d_ends[0])
    top = float(np.sqrt(reach[-1, 1]) * d_ends[1]) if np.isfinite(reach).all() else None
    return _explain(v0, v1, top)


def _check_speeds(fps: float, v0: float, v1: float) -> None:
    if not fps > 0 or v0 < 0 or v1 < 0:
        raise ConfigError(f"need fps > 0 and speeds >= 0, got fps={fps}, {v0}, {v1}")


def _time_spline(w: NDArray[np.float64], vlim: NDArray[np.float64], alim: NDArray[np.float64],
                 cartesian: bool, fps: float, v0: float, v1: float,
                 config: TimingConfig,
                 end_tangent: NDArray[np.float64] | None = None) -> TimedPath:  # fmt: skip
    _check_speeds(fps, v0, v1)
    ss, idx = chord_parameter(w)
    ws = np.interp(np.arange(len(w)), idx, ss)
    if len(ss) < 2:
        why = "fewer than 2 distinct waypoints"
        return _fail(TimingStatus.DEGENERATE_PATH, why, w.shape[1], ws)
    bc: Any = "not-a-knot"
    if end_tangent is not None:  # clamp dq/ds at the end: the unit direction it must leave in
        u = np.asarray(end_tangent, dtype=float)
        norm = float(np.linalg.norm(u))
        if norm > 1e-12 and len(ss) > 2:
            bc = ("not-a-knot", (1, u / norm))
    if _solver(config) == "numba":  # no toppra at all
        path: Any = SplinePath(ss, w[idx], bc)
    else:
        path = require("toppra").SplineInterpolator(ss, w[idx], bc_type=bc)
    return _time_geometric(path, float(ss[-1]), ws, w[0], w[-1], vlim, alim, cartesian, fps,
                           v0, v1, config)  # fmt: skip


def _toppra(path: Any, grid: NDArray[np.float64], v: NDArray[np.float64],
            a: NDArray[np.float64], cartesian: bool) -> Any:  # fmt: skip
    """toppra's instance for these limits (speed/acceleration norms, or per joint)."""
    if cartesian:
        constraints = [make_speed_norm_constraint(float(v[0])),
                       make_accel_norm_constraint(float(a[0]))]  # fmt: skip
    else:
        cons = require("toppra.constraint")
        constraints = [cons.JointVelocityConstraint(v), cons.JointAccelerationConstraint(a)]
    return seidel_toppra(constraints, path, grid)


def _time_geometric(path: Any, s_end: float, ws: NDArray[np.float64], first: NDArray[np.float64],
                    last: NDArray[np.float64], vlim: NDArray[np.float64],
                    alim: NDArray[np.float64], cartesian: bool, fps: float, v0: float, v1: float,
                    config: TimingConfig) -> TimedPath:  # fmt: skip
    """TOPP-RA on a toppra geometric path over [0, s_end], then check and sample."""
    dof = len(first)
    grid = np.arange(config.grid_points, dtype=float) * (s_end / (config.grid_points - 1))
    grid[-1] = s_end
    d_ends = np.linalg.norm(path(grid[[0, -1]], 1), axis=1)
    if not np.all(d_ends > 1e-12):
        return _fail(TimingStatus.DEGENERATE_PATH, "the path has zero tangent at an end", dof, ws)
    scale_v, scale_a, ratios = 1.0, 1.0, (0.0, 0.0)
    solver = _solver(config)
    if solver == "numba" and hasattr(path, "piecewise"):  # every round in one compiled call
        return _time_compiled(path, grid, ws, first, last, vlim, alim, cartesian, fps, v0, v1,
                              d_ends, config)  # fmt: skip
    derivs = (path(grid, 1), path(grid, 2)) if solver == "numba" else None
    for rounds in range(config.max_resolves + 1):
        v, a = vlim * scale_v, alim * scale_a
        if derivs is None:
            inst = _toppra(path, grid, v, a, cartesian)
            sd = inst.compute_parameterization(v0 / d_ends[0], v1 / d_ends[1])[1]
        else:
            rows = _rows(*derivs, v, a, grid, cartesian)
            sd = topp_ra.solve(rows, grid, v0 / d_ends[0], v1 / d_ends[1])
        if sd is None or not np.all(np.isfinite(sd)):
            if solver == "numba":  # its own reachable sets
                top = topp_ra.reachable_end_speed(rows, grid, v0 / d_ends[0])
                why = _explain(v0, v1, None if top is None else top * float(d_ends[1]))
            else:
                why = _diagnose(_toppra(path, grid, v, a, cartesian), v0, v1, d_ends)
            why += f" (limit scale {scale_v:.3g}, {scale_a:.3g})"
            return _fail(TimingStatus.INFEASIBLE, why, dof, ws, rounds, ratios)
        law = TimeLaw.build(grid, np.asarray(sd, dtype=float), fps)
        n = int(round(law.duration * fps))
        factor = max(config.check_factor, -(-64 // max(n, 1)))
        dense = np.arange(n * factor + 1, dtype=float) / (fps * factor)  # holds every sample
        s, pos, vel, acc = law.evaluate(path, dense)
        ratios = _ratios(vel, acc, vlim, alim, cartesian)
        if max(ratios) <= 1.0 + config.tolerance:
            keep = slice(None, None, factor)
            pos = pos[keep].copy()
            pos[0], pos[-1] = first, last
            return TimedPath(TimingStatus.OK, "", dense[keep], pos, vel[keep], acc[keep],
                             s[keep], ws, law.duration, rounds, ratios)  # fmt: skip
        scale_v *= min(1.0, 0.99 / ratios[0])
        scale_a *= min(1.0, 0.99 / ratios[1])
    why = f"dense check over limits by {ratios} after {config.max_resolves} resolves"
    return _fail(TimingStatus.LIMITS_EXCEEDED, why, dof, ws, config.max_resolves, ratios)


def _rows(d1: NDArray[np.float64], d2: NDArray[np.float64], v: NDArray[np.float64],
          a: NDArray[np.float64], grid: NDArray[np.float64], cartesian: bool) -> StageRows:
    """The TOPP-RA rows of these limits (speed/acceleration norms, or per joint)."""
    if cartesian:
        return speed_accel_norm_rows(d1, d2, float(v[0]), float(a[0]) * INSCRIBE,
                                     ACCEL_NORMALS)  # fmt: skip
    return joint_box_rows(d1, d2, v, a, grid)


def _time_compiled(path: Piecewise, grid: NDArray[np.float64], ws: NDArray[np.float64],
                   first: NDArray[np.float64], last: NDArray[np.float64],
                   vlim: NDArray[np.float64], alim: NDArray[np.float64], cartesian: bool,
                   fps: float, v0: float, v1: float, d_ends: NDArray[np.float64],
                   config: TimingConfig) -> TimedPath:  # fmt: skip
    """:func:`_time_geometric`'s rounds as :func:`rrs.core.timing_compiled.time_piecewise`."""
    breaks, coefs = path.piecewise()
    status, rounds, peaks, scales, duration, times, s, pos, vel, acc = (
        timing_compiled.time_piecewise(
            np.ascontiguousarray(breaks, dtype=float), np.ascontiguousarray(coefs, dtype=float),
            grid, v0 / d_ends[0], v1 / d_ends[1], vlim, alim, cartesian, ACCEL_NORMALS,
            INSCRIBE, float(fps), int(config.check_factor), float(config.tolerance),
            int(config.max_resolves)))  # fmt: skip
    ratios = (float(peaks[0]), float(peaks[1]))
    if status == timing_compiled.OK:
        pos[0], pos[-1] = first, last
        return TimedPath(TimingStatus.OK, "", times, pos, vel, acc, s, ws, float(duration),
                         int(rounds), ratios)  # fmt: skip
    dof = len(first)
    if status == timing_compiled.INFEASIBLE:
        curve: Any = path  # a piecewise path is also the callable path(s, order)
        rows = _rows(curve(grid, 1), curve(grid, 2), vlim * scales[0], alim * scales[1], grid,
                     cartesian)  # fmt: skip
        top = topp_ra.reachable_end_speed(rows, grid, v0 / d_ends[0])
        why = _explain(v0, v1, None if top is None else top * float(d_ends[1]))
        why += f" (limit scale {scales[0]:.3g}, {scales[1]:.3g})"
        return _fail(TimingStatus.INFEASIBLE, why, dof, ws, int(rounds), ratios)
    why = f"dense check over limits by {ratios} after {config.max_resolves} resolves"
    return _fail(TimingStatus.LIMITS_EXCEEDED, why, dof, ws, config.max_resolves, ratios)


def time_cartesian_path(
    waypoints: NDArray[np.float64],
    *,
    limits: CartesianLimits,
    fps: float,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    config: TimingConfig = TimingConfig(),
) -> TimedPath:
    """Time an EE position path under speed-norm and acceleration-norm limits.

    Args:
        waypoints: EE positions, shape (N, 3), m.
        limits: Speed (m/s) and acceleration (m/s^2) norm limits.
        fps: Output sampling rate, Hz (any positive rate).
        start_speed: Speed at the first waypoint, m/s, along the path.
        end_speed: Speed at the last waypoint, m/s, along the path.
        config: Grid, check and resolve options.
    """
    w = _check_waypoints(waypoints, 3)
    vlim, alim = np.array([limits.speed]), np.array([limits.acceleration])
    return _time_spline(w, vlim, alim, True, fps, start_speed, end_speed, config)


def time_joint_path(
    waypoints: NDArray[np.float64],
    *,
    limits: JointLimitsVA,
    fps: float,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    config: TimingConfig = TimingConfig(),
    end_tangent: NDArray[np.float64] | None = None,
) -> TimedPath:
    """Time a joint-space path under per-joint velocity and acceleration limits.

    Args:
        waypoints: Joint configurations, shape (N, n), rad.
        limits: Per-joint velocity (n,) and acceleration (n,) limits.
        fps: Output sampling rate, Hz (e.g. 20 for a dataset, 500 for a controller).
        start_speed: Joint-velocity norm at the first waypoint, rad/s, along the path.
        end_speed: Joint-velocity norm at the last waypoint, rad/s, along the path.
        config: Grid, check and resolve options.
        end_tangent: Joint-space direction (n,) the path must end in (None: free), e.g.
            the direction the reference continues in, so the joined motion has no kink.
    """
    vlim = np.asarray(limits.velocity, dtype=float)
    w = _check_waypoints(waypoints, len(vlim))
    alim = np.asarray(limits.acceleration, dtype=float)
    return _time_spline(w, vlim, alim, False, fps, start_speed, end_speed, config, end_tangent)


def time_cartesian_curve(
    curve: Curve,
    *,
    limits: CartesianLimits,
    fps: float,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    config: TimingConfig = TimingConfig(),
) -> TimedPath:
    """Time an analytic EE curve p(s), s in [0, curve.interval] (e.g. the Hermite approach).

    Same as :func:`time_cartesian_path` but toppra works on the exact curve instead of a
    spline through samples; ``path_s`` is then the curve's own parameter and
    ``waypoint_s`` is ``[0, interval]``.

    Args:
        curve: Callable ``curve(s, order) -> (n, 3)`` (order 0, 1, 2) with ``interval``.
        limits: Speed (m/s) and acceleration (m/s^2) norm limits.
        fps: Output sampling rate, Hz.
        start_speed: Speed at s = 0, m/s.
        end_speed: Speed at s = interval, m/s.
        config: Grid, check and resolve options.
    """
    _check_speeds(fps, start_speed, end_speed)
    ends = curve(np.array([0.0, curve.interval]), 0)
    ws = np.array([0.0, curve.interval])
    if not np.linalg.norm(ends[1] - ends[0]) > 1e-9:
        return _fail(TimingStatus.DEGENERATE_PATH, "the curve's ends coincide", 3, ws)
    vlim, alim = np.array([limits.speed]), np.array([limits.acceleration])
    path = curve if _solver(config) == "numba" else curve_path(curve)
    return _time_geometric(path, curve.interval, ws, ends[0], ends[1], vlim, alim, True, fps,
                           start_speed, end_speed, config)  # fmt: skip
