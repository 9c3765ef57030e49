"""The ``numba`` timing of a path of cubic pieces in one compiled call.

What :func:`rrs.core.timing._time_geometric` does per round, fused: the path's first two
derivatives at the gridpoints, the limit rows (:func:`rrs.core.topp_rows.
speed_accel_norm_rows` for EE paths, :func:`rrs.core.topp_rows.joint_box_rows` for joint
paths), the TOPP-RA passes (:mod:`rrs.core.topp_ra`), the time law
(:meth:`rrs.core._topp.TimeLaw.build`), the dense check (:mod:`rrs.core.dense_check`) and
the shrink-and-resolve rounds. ``tests/rrs/test_timing_compiled.py`` compares it with the
round-by-round path, which toppra's checks cover.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rrs.core._jit import jit
from rrs.core.dense_check import dense
from rrs.core.topp_ra import _solve

#: Outcomes, as :class:`rrs.core.timing.TimingStatus`: timed, no parameterisation, still
#: over the limits after the resolves.
OK, INFEASIBLE, LIMITS_EXCEEDED = 0, 1, 2


@jit
def _derivatives(breaks: Any, coefs: Any, s: Any) -> tuple[Any, Any]:
    """p'(s) and p''(s) (n, dof) of the cubic pieces at s (n,)."""
    d1, d2 = np.empty((len(s), coefs.shape[2])), np.empty((len(s), coefs.shape[2]))
    for k in range(len(s)):
        j = min(max(np.searchsorted(breaks, s[k], side="right") - 1, 0), coefs.shape[1] - 1)
        z = s[k] - breaks[j]
        for d in range(coefs.shape[2]):
            c0, c1, c2 = coefs[0, j, d], coefs[1, j, d], coefs[2, j, d]
            d1[k, d] = (3 * c0 * z + 2 * c1) * z + c2
            d2[k, d] = 6 * c0 * z + 2 * c1
    return d1, d2


@jit
def _norm_rows(d1: Any, d2: Any, vmax: float, amax: float,
               normals: Any) -> tuple[Any, Any, Any, Any]:  # fmt: skip
    """``speed_accel_norm_rows``: ``n_k . (p' u + p'' x) <= amax``, ``x <= (vmax / |p'|)^2``."""
    g, rows = len(d1), len(normals)
    a, b, x_max = np.empty((g, rows)), np.empty((g, rows)), np.empty(g)
    c = np.full((g, rows), -amax)
    for i in range(g):
        speed = math.sqrt(d1[i, 0] ** 2 + d1[i, 1] ** 2 + d1[i, 2] ** 2)
        x_max[i] = (vmax / max(speed, 1e-12)) ** 2
        for r in range(rows):
            a[i, r] = d1[i, 0] * normals[r, 0] + d1[i, 1] * normals[r, 1] + d1[i, 2] * normals[r, 2]
            b[i, r] = d2[i, 0] * normals[r, 0] + d2[i, 1] * normals[r, 1] + d2[i, 2] * normals[r, 2]
    return a, b, c, x_max


@jit
def _box_rows(d1: Any, d2: Any, vlim: Any, alim: Any,
              deltas: Any) -> tuple[Any, Any, Any, Any]:  # fmt: skip
    """``joint_box_rows``: ``|q'_j sd| <= v_j`` and ``|q'_j u + q''_j x| <= a_j`` at gridpoint
    i and, by the interpolation scheme, at i + 1 through ``x + 2 d_i u``."""
    g, n = d1.shape
    a, b, c, x_max = np.empty((g, 4 * n)), np.empty((g, 4 * n)), np.empty((g, 4 * n)), np.empty(g)
    for i in range(g):
        x_max[i] = math.inf
        for j in range(n):
            if d1[i, j] != 0.0:
                x_max[i] = min(x_max[i], (vlim[j] / abs(d1[i, j])) ** 2)
        nxt, h = min(i + 1, g - 1), 2.0 * deltas[i] if i < g - 1 else 0.0
        for j in range(n):
            for sign, col in ((1.0, j), (-1.0, n + j)):
                a[i, col], b[i, col], c[i, col] = sign * d1[i, j], sign * d2[i, j], -alim[j]
                an, bn = sign * d1[nxt, j], sign * d2[nxt, j]
                a[i, 2 * n + col], b[i, 2 * n + col] = an + h * bn, bn
                c[i, 2 * n + col] = -alim[j]
    return a, b, c, x_max


@jit
def time_piecewise(breaks: Any, coefs: Any, grid: Any, sd_start: float, sd_end: float,
                   vlim: Any, alim: Any, cartesian: bool, normals: Any, inscribe: float,
                   fps: float, check_factor: int, tolerance: float,
                   max_resolves: int) -> tuple[Any, ...]:  # fmt: skip
    """(status, rounds, peak ratios (2,), limit scales (2,), duration, times, s, positions,
    velocities, accelerations) of the timed path, sampled at ``fps``."""
    d1, d2 = _derivatives(breaks, coefs, grid)
    deltas = grid[1:] - grid[:-1]
    scales, peaks = np.ones(2), np.zeros(2)
    empty, empty2 = np.zeros(0), np.zeros((0, coefs.shape[2]))
    for rounds in range(max_resolves + 1):
        if cartesian:
            a, b, c, x_max = _norm_rows(d1, d2, vlim[0] * scales[0],
                                        alim[0] * scales[1] * inscribe, normals)  # fmt: skip
        else:
            a, b, c, x_max = _box_rows(d1, d2, vlim * scales[0], alim * scales[1], deltas)
        status, xs = _solve(a, b, c, x_max, deltas, sd_start**2, sd_end**2)
        sd = np.sqrt(xs)
        if status or not np.all(np.isfinite(sd)):
            return INFEASIBLE, rounds, peaks, scales, 0.0, empty, empty, empty2, empty2, empty2
        t = np.zeros(len(grid))  # the time law (TimeLaw.build)
        for i in range(len(deltas)):
            t[i + 1] = t[i] + 2.0 * deltas[i] / max(sd[i] + sd[i + 1], 1e-300)
        periods = max(1, int(math.ceil(t[-1] * fps - 1e-6)))
        duration = periods / fps
        delta = max(duration - t[-1], 0.0)
        n = int(round(duration * fps))
        factor = max(check_factor, -(-64 // max(n, 1)))
        times = np.arange(n * factor + 1) / (fps * factor)
        s, pos, vel, acc, peak_v, peak_a = dense(
            grid, sd, t, duration, delta, 1.5 * delta / duration >= 0.5, times, breaks, coefs,
            vlim, alim, cartesian)  # fmt: skip
        peaks[0], peaks[1] = peak_v, peak_a
        if max(peak_v, peak_a) <= 1.0 + tolerance:
            return (OK, rounds, peaks, scales, duration, times[::factor].copy(),
                    s[::factor].copy(), pos[::factor].copy(), vel[::factor].copy(),
                    acc[::factor].copy())  # fmt: skip
        scales[0] *= min(1.0, 0.99 / peaks[0])
        scales[1] *= min(1.0, 0.99 / peaks[1])
    return LIMITS_EXCEEDED, max_resolves, peaks, scales, 0.0, empty, empty, empty2, empty2, empty2
