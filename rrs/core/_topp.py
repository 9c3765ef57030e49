"""TOPP-RA internals: the geometric path, the speed-norm constraint, the time law.

The path is toppra's cubic spline through the waypoints, parameterised by cumulative
chord length ``s`` (m or rad). toppra (seidel solver) gives the time-optimal path
velocities ``sd_i`` at the gridpoints; between gridpoints the path acceleration is
constant (the law of toppra's ``ParametrizeConstAccel``), so
``dt_i = 2 ds_i / (sd_i + sd_{i+1})``. The duration is then stretched to a whole
number of periods by a smoothstep time warp ``tau(t) = t - delta * g(t / T')``, whose
rate is 1 at both ends, so the start and end speeds survive the stretch.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require


def chord_parameter(waypoints: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[Any]]:
    """Cumulative chord length (K,) of the waypoints kept, and their indices (K,).

    Waypoints closer than 1e-9 to the previous kept one are dropped.
    """
    seg = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 1e-9])
    idx = np.flatnonzero(keep)
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints[idx], axis=0), axis=1))])
    return ss, idx


class Curve(Protocol):
    """An analytic path p(s) on [0, interval]: ``curve(s, order)`` -> (n, dof)."""

    @property
    def interval(self) -> float: ...

    def __call__(self, s: NDArray[np.float64], order: int, /) -> NDArray[np.float64]: ...


@functools.cache
def _classes() -> dict[str, Any]:
    """toppra subclasses, defined once on first use (toppra is imported lazily)."""
    lc = require("toppra.constraint")
    interp = require("toppra.interpolator")
    base = require("toppra.algorithm.algorithm")
    topp = require("toppra.algorithm")
    seidel = require("toppra.solverwrapper.cy_seidel_solverwrapper")

    class SeidelTOPPRA(topp.TOPPRA):  # type: ignore[name-defined]
        """toppra's TOPPRA on its seidel solver wrapper, built without the solver probe.

        ``ReachabilityAlgorithm.__init__`` asks importlib for qpOASES and cvxpy on every
        construction to pick a default solver; the solver here is always seidel, so the
        wrapper is built directly. Everything else is toppra's own algorithm.
        """

        def __init__(self, constraints: list[Any], path: Any, gridpoints: Any) -> None:
            base.ParameterizationAlgorithm.__init__(self, constraints, path, gridpoints=gridpoints)
            self.solver_wrapper = seidel.seidelWrapper(
                self.constraints, self.path, self.gridpoints, solve_lp1d=True
            )

    class SpeedNormConstraint(lc.LinearConstraint):  # type: ignore[name-defined]
        def __init__(self, vmax: float) -> None:
            super().__init__()
            self.dof, self.vmax = -1, vmax

        def compute_constraint_params(self, path: Any, gridpoints: Any, *a: Any, **k: Any) -> Any:
            dp = np.linalg.norm(path(gridpoints, 1), axis=1)
            xbound = np.zeros((len(gridpoints), 2))
            xbound[:, 1] = (self.vmax / np.maximum(dp, 1e-12)) ** 2
            return None, None, None, None, None, None, xbound

    class AccelNormConstraint(lc.LinearConstraint):  # type: ignore[name-defined]
        def __init__(self, amax: float) -> None:
            super().__init__()
            self.dof, self.identical, self.amax = 3, True, amax

        def compute_constraint_params(self, path: Any, gridpoints: Any, *a: Any, **k: Any) -> Any:
            ps, pss = path(gridpoints, 1), path(gridpoints, 2)
            g = np.full(len(ACCEL_NORMALS), self.amax * INSCRIBE)
            return ps, pss, np.zeros_like(ps), ACCEL_NORMALS, g, None, None

    class CurvePath(interp.AbstractGeometricPath):  # type: ignore[name-defined]
        def __init__(self, curve: Curve) -> None:
            self.curve = curve
            self._dof = int(np.shape(curve(np.zeros(1), 0))[1])

        def __call__(self, path_positions: Any, order: int = 0) -> Any:
            s = np.atleast_1d(np.asarray(path_positions, dtype=float))
            out = self.curve(s, order)
            return out if np.ndim(path_positions) else out[0]

        @property
        def dof(self) -> int:
            return self._dof

        @property
        def path_interval(self) -> NDArray[np.float64]:
            return np.array([0.0, self.curve.interval])

    return {"speed": SpeedNormConstraint, "accel": AccelNormConstraint, "curve": CurvePath,
            "toppra": SeidelTOPPRA}  # fmt: skip


def seidel_toppra(constraints: list[Any], path: Any, gridpoints: NDArray[np.float64]) -> Any:
    """toppra's ``TOPPRA(constraints, path, gridpoints, solver_wrapper="seidel")``, probe-free."""
    return _classes()["toppra"](constraints, path, gridpoints)


def make_speed_norm_constraint(vmax: float) -> Any:
    """toppra constraint ``|p'(s)| sd <= vmax`` (a bound on ``x = sd^2`` per gridpoint)."""
    return _classes()["speed"](vmax)


def curve_path(curve: Curve) -> Any:
    """A toppra geometric path evaluating an analytic :class:`Curve`."""
    return _classes()["curve"](curve)


def _ball_normals() -> NDArray[np.float64]:
    dirs = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=3)))
    dirs = dirs[np.any(dirs != 0, axis=1)]
    return np.asarray(dirs / np.linalg.norm(dirs, axis=1, keepdims=True))


#: The polytope {x : n_k . x <= 1} over the 26 normals reaches |x| = 1.128 at its
#: vertices; scaling g by 1/1.13 inscribes it in the unit ball.
INSCRIBE = 1.0 / 1.13

#: The 26 unit normals (26, 3) of the acceleration polytope.
ACCEL_NORMALS = _ball_normals()


def make_accel_norm_constraint(amax: float) -> Any:
    """toppra constraint ``|p'(s) sdd + p''(s) sd^2| <= amax`` (inscribed 26-face polytope)."""
    return _classes()["accel"](amax)


@dataclass(frozen=True)
class TimeLaw:
    """s(t) of the constant-path-acceleration law, then the whole-period time warp.

    Attributes:
        grid: Gridpoints s_i, shape (G,).
        sd: Path velocities at the gridpoints, shape (G,).
        t: Times of the gridpoints before the warp, shape (G,), s.
        duration: Warped duration T' (whole number of periods), s.
        delta: T' - T, s.
        uniform: Whether the warp is a uniform stretch (used for a single period).
    """

    grid: NDArray[np.float64]
    sd: NDArray[np.float64]
    t: NDArray[np.float64]
    duration: float
    delta: float
    uniform: bool

    @classmethod
    def build(cls, grid: NDArray[np.float64], sd: NDArray[np.float64], fps: float) -> TimeLaw:
        ds = np.diff(grid)
        dt = 2.0 * ds / np.maximum(sd[:-1] + sd[1:], 1e-300)
        t = np.concatenate([[0.0], np.cumsum(dt)])
        raw = float(t[-1])
        periods = max(1, int(np.ceil(raw * fps - 1e-6)))
        dur = periods / fps
        delta = max(dur - raw, 0.0)
        return cls(grid, sd, t, dur, delta, uniform=1.5 * delta / dur >= 0.5)

    def warp(
        self, times: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Unwarped time tau (n,), its rate dtau/dt (n,) and d2tau/dt2 (n,)."""
        big = self.duration
        if self.uniform:
            c = (big - self.delta) / big
            return times * c, np.full_like(times, c), np.zeros_like(times)
        x = np.clip(times / big, 0.0, 1.0)
        tau = times - self.delta * (3 * x**2 - 2 * x**3)
        rate = 1.0 - self.delta / big * 6 * x * (1 - x)
        acc = -self.delta / big**2 * 6 * (1 - 2 * x)
        return tau, rate, acc

    def path_state(
        self, tau: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Path parameter s, sd and sdd at unwarped times tau, each shape (n,)."""
        tau = np.clip(tau, 0.0, self.t[-1])
        i = np.clip(np.searchsorted(self.t, tau, side="right") - 1, 0, len(self.t) - 2)
        h = tau - self.t[i]
        dt = self.t[i + 1] - self.t[i]
        u = (self.sd[i + 1] - self.sd[i]) / np.maximum(dt, 1e-300)
        s = np.minimum(self.grid[i] + self.sd[i] * h + 0.5 * u * h**2, self.grid[-1])
        return s, self.sd[i] + u * h, u

    def evaluate(self, path: Any, times: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Path parameter (n,), positions, velocities and accelerations (n, dof) at times."""
        tau, rate, rate_d = self.warp(times)
        s, sd, sdd = self.path_state(tau)
        d1, d2 = path(s, 1), path(s, 2)
        vel_tau = d1 * sd[:, None]
        acc_tau = d2 * (sd**2)[:, None] + d1 * sdd[:, None]
        vel = vel_tau * rate[:, None]
        acc = acc_tau * (rate**2)[:, None] + vel_tau * rate_d[:, None]
        return s, path(s, 0), vel, acc
