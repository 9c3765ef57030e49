"""TOPP-RA (Pham & Pham 2018) on the rows of :mod:`rrs.core.topp_rows`, compiled with numba.

The state is ``x = sd^2``, the control ``u = sdd``, with ``x_{i+1} = x_i + 2 d_i u_i``; the
limits are rows ``a u + b x + c <= 0``, ``0 <= x <= x_max``. A row with ``a > 0`` bounds u
from above by ``u <= q x + p`` (``q = -b/a``, ``p = -c/a``), one with ``a < 0`` from below;
rows without u bound x.

1. Backward pass: the controllable sets ``K_N = [x_end, x_end]`` and
   ``K_i = {x : exists u, rows of i hold, x + 2 d_i u in K_{i+1}}``.
2. Forward pass: from ``x_0`` the largest ``u_i`` that keeps ``x_{i+1}`` in ``K_{i+1}``.

Each stage's problem has two variables and is solved in closed form. The passes follow
toppra's ``TOPPRA.compute_parameterization`` step for step (its ``seidel`` wrapper's
variable bounds of +-1e8, the clamp of ``K_i`` at 0, the start-speed tolerance, the
forward step's shrink and retries), so the two agree to rounding:
``tests/rrs/test_topp_ra.py`` compares them on Hermite approaches and joint splines,
feasible and not. An infeasible path is explained by :func:`reachable_end_speed`
(toppra's ``compute_reachable_sets``).

numba is a dependency; where it is missing, asking for this solver is an error saying how
to install it. The kernels compile on first use and are cached on disk next to this module
(``python -m rrs.core.kernels`` compiles them ahead).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import HAVE_NUMBA, jit
from rrs.core._optional import require
from rrs.core.topp_rows import StageRows

#: toppra's bounds on u and x inside its seidel solver wrapper.
_VAR_BOUND = 1e8
#: |a| below this makes a row a bound on x alone (seidel's TINY).
_ZERO = 1e-10
#: toppra's constants: start-speed tolerance, forward-step shrink, retry budget.
_SMALL, _TINY, _MAX_TRIES = 1e-5, 1e-8, 10


@jit
def _x_ranges(a: Any, b: Any, c: Any, x_max: Any) -> Any:
    """[lo, hi] per gridpoint (G, 2): the x where its rows leave some u (toppra's feasible
    sets; hi < lo where none)."""
    rows = a.shape[1]
    ranges = np.empty((len(a), 2))
    for i in range(len(a)):
        lo, hi = 0.0, min(x_max[i], _VAR_BOUND)
        for r in range(rows):
            if abs(a[i, r]) <= _ZERO:  # a bound on x alone: b x + c <= 0
                if b[i, r] > 0:
                    hi = min(hi, -c[i, r] / b[i, r])
                elif b[i, r] < 0:
                    lo = max(lo, -c[i, r] / b[i, r])
                elif c[i, r] > _ZERO:
                    hi = -math.inf
        for j in range(-1, rows):  # each lower line j stays under each upper line k
            if j >= 0 and not a[i, j] < -_ZERO:
                continue
            q_lo, p_lo = (0.0, -_VAR_BOUND) if j < 0 else (-b[i, j] / a[i, j], -c[i, j] / a[i, j])
            for k in range(-1, rows):
                if k >= 0 and not a[i, k] > _ZERO:
                    continue
                q_up = 0.0 if k < 0 else -b[i, k] / a[i, k]
                p_up = _VAR_BOUND if k < 0 else -c[i, k] / a[i, k]
                dq, dp = q_lo - q_up, p_up - p_lo
                if dq > 0:
                    hi = min(hi, dp / dq)
                elif dq < 0:
                    lo = max(lo, dp / dq)
                elif dp < 0:
                    hi = -math.inf
        ranges[i, 0], ranges[i, 1] = lo, hi
    return ranges


@jit
def _solve(a: Any, b: Any, c: Any, x_max: Any, deltas: Any, x_start: float,
           x_end: float) -> tuple[int, Any]:  # fmt: skip
    """(status, x): status 0 ok, 1 a controllable set is empty, 2 the start is outside K_0
    or the forward pass ran out of retries; x: sd^2 per gridpoint (N + 1,).
    """
    n, rows = len(deltas), a.shape[1]
    ranges = _x_ranges(a, b, c, x_max)
    sets = np.empty((n + 1, 2))
    k0 = k1 = x_end
    sets[n, 0], sets[n, 1] = k0, k1
    for i in range(n - 1, -1, -1):  # backward: K_i, the x that reach K_{i+1} via x + h u
        h, lo, hi = 2.0 * deltas[i], ranges[i, 0], ranges[i, 1]
        for r in range(rows):
            if abs(a[i, r]) <= _ZERO:
                continue
            lower = a[i, r] < 0  # u >= q x + p against the top of K_{i+1}, else u <= ...
            q, p = -b[i, r] / a[i, r], -c[i, r] / a[i, r]
            cc, rr = 1.0 + h * q, (k1 if lower else k0) - h * p
            if cc == 0:
                if (rr < 0) if lower else (rr > 0):
                    return 1, sets[:, 0]
            elif lower == (cc > 0):
                hi = min(hi, rr / cc)
            else:
                lo = max(lo, rr / cc)
        hi = min(hi, k1 + h * _VAR_BOUND)  # toppra's u >= -1e8 and u <= 1e8
        lo = max(lo, k0 - h * _VAR_BOUND)
        if not lo <= hi + 1e-12 * max(1.0, abs(hi)):
            return 1, sets[:, 0]
        k0, k1 = max(min(lo, hi), 0.0), hi
        sets[i, 0], sets[i, 1] = k0, k1
    xs = np.empty(n + 1)
    if x_start + _SMALL < sets[0, 0] or sets[0, 1] + _SMALL < x_start:
        return 2, xs
    x = xs[0] = x_start
    i = tries = 0
    while i < n:  # forward: the largest u keeping x_{i+1} in K_{i+1}
        h = 2.0 * deltas[i]
        u_hi, u_lo = (sets[i + 1, 1] - x) / h, (sets[i + 1, 0] - x) / h
        u_hi, u_lo = min(u_hi, _VAR_BOUND), max(u_lo, -_VAR_BOUND)
        for r in range(rows):
            if a[i, r] > _ZERO:
                u_hi = min(u_hi, (-b[i, r] / a[i, r]) * x + (-c[i, r] / a[i, r]))
            elif a[i, r] < -_ZERO:
                u_lo = max(u_lo, (-b[i, r] / a[i, r]) * x + (-c[i, r] / a[i, r]))
        feasible = ranges[i, 0] - _ZERO <= x <= ranges[i, 1] + _ZERO
        if not (feasible and u_lo <= u_hi + _ZERO):
            if tries >= _MAX_TRIES:
                return 2, xs
            x = xs[i] = max(x - _TINY, 0.999 * x)
            tries += 1
            continue
        tries = 0
        x_next = x + h * u_hi
        x_next = max(x_next - _TINY, 0.9999 * x_next)
        x = xs[i + 1] = min(sets[i + 1, 1], max(sets[i + 1, 0], x_next))
        i += 1
    return 0, xs


@jit
def _reach(a: Any, b: Any, c: Any, x_max: Any, deltas: Any, x_start: float) -> tuple[int, float]:
    """(status, top): the largest x at the last gridpoint reachable from ``x_start`` (toppra's
    ``compute_reachable_sets``); status 1 where a reachable set is empty.

    Stage i maps ``L_i`` to the range of ``x + h u`` (h = 2 d_i) over the x in ``L_i`` and
    the u its rows allow, with ``x + h u`` inside the next gridpoint's feasible x range. With
    h > 0 the top is ``max_x min_k (x + h (q_k x + p_k))`` over the upper lines k (a concave
    function: its maximum is at an end of the x range or where two lines cross), the bottom
    the same with the lower lines.
    """
    n, rows = len(deltas), a.shape[1]
    feas = _x_ranges(a, b, c, x_max)  # toppra's feasible sets X_i
    l0 = l1 = x_start
    for i in range(n):
        h = 2.0 * deltas[i]
        # lines (q, p) of u: the rows', toppra's +-1e8, and the next set's slab on x + h u
        up_q, up_p = [0.0, -1.0 / h], [_VAR_BOUND, feas[i + 1, 1] / h]
        lo_q, lo_p = [0.0, -1.0 / h], [-_VAR_BOUND, feas[i + 1, 0] / h]
        for r in range(rows):
            if a[i, r] > _ZERO:
                up_q.append(-b[i, r] / a[i, r])
                up_p.append(-c[i, r] / a[i, r])
            elif a[i, r] < -_ZERO:
                lo_q.append(-b[i, r] / a[i, r])
                lo_p.append(-c[i, r] / a[i, r])
        lo, hi = max(l0, feas[i, 0]), min(l1, feas[i, 1])
        for j in range(len(lo_q)):  # where every lower line stays under every upper line
            for k in range(len(up_q)):
                dq, dp = lo_q[j] - up_q[k], up_p[k] - lo_p[j]
                if dq > 0:
                    hi = min(hi, dp / dq)
                elif dq < 0:
                    lo = max(lo, dp / dq)
                elif dp < 0:
                    return 1, 0.0
        if not lo <= hi + 1e-12 * max(1.0, abs(hi)):
            return 1, 0.0
        hi = max(hi, lo)
        l0, l1 = _extreme(lo_q, lo_p, lo, hi, h, False), _extreme(up_q, up_p, lo, hi, h, True)
        l0 = max(l0, 0.0)
    return 0, l1


@jit
def _extreme(qs: Any, ps: Any, lo: float, hi: float, h: float, top: bool) -> float:
    """max over x in [lo, hi] of min_k (x + h (q_k x + p_k)) (``top``), else min of max."""
    best = -math.inf if top else math.inf
    xs = [lo, hi]
    for j in range(len(qs)):
        for k in range(j):
            if qs[j] != qs[k]:
                x = (ps[k] - ps[j]) / (qs[j] - qs[k])
                if lo < x < hi:
                    xs.append(x)
    for x in xs:
        val = math.inf if top else -math.inf
        for k in range(len(qs)):
            v = x + h * (qs[k] * x + ps[k])
            val = min(val, v) if top else max(val, v)
        best = max(best, val) if top else min(best, val)
    return best


def solve(rows: StageRows, grid: NDArray[np.float64], sd_start: float,
          sd_end: float) -> NDArray[np.float64] | None:  # fmt: skip
    """Time-optimal path velocities sd (N + 1,) at the gridpoints, or None if infeasible.

    Args:
        rows: The limits at every gridpoint.
        grid: Gridpoints (N + 1,), increasing.
        sd_start: Path velocity at s_0.
        sd_end: Path velocity at s_N.
    """
    _check_numba()
    status, xs = _solve(np.ascontiguousarray(rows.a), np.ascontiguousarray(rows.b),
                           np.ascontiguousarray(rows.c), np.asarray(rows.x_max, dtype=float),
                           np.diff(grid), float(sd_start) ** 2, float(sd_end) ** 2)  # fmt: skip
    return None if status else np.sqrt(xs)


def reachable_end_speed(rows: StageRows, grid: NDArray[np.float64],
                        sd_start: float) -> float | None:  # fmt: skip
    """The largest path velocity sd at the last gridpoint reachable from ``sd_start`` under the
    rows (toppra's ``compute_reachable_sets``), or None where no motion from it is feasible."""
    _check_numba()
    status, top = _reach(np.ascontiguousarray(rows.a), np.ascontiguousarray(rows.b),
                         np.ascontiguousarray(rows.c), np.asarray(rows.x_max, dtype=float),
                         np.diff(grid), float(sd_start) ** 2)  # fmt: skip
    return None if status else math.sqrt(top)


def _check_numba() -> None:
    if not HAVE_NUMBA:
        require("numba")  # raises DependencyError: how to install it
