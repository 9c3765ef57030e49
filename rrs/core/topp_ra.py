"""TOPP-RA (Pham & Pham 2018) on second-order linear constraints, in NumPy.

The path is discretised at gridpoints ``s_0 < ... < s_N``; the state is ``x = sd^2`` and
the control ``u = sdd``, constant on each stage, so ``x_{i+1} = x_i + 2 d_i u_i`` with
``d_i = s_{i+1} - s_i``. The limits at gridpoint ``i`` (collocation) are rows

    a_ir u + b_ir x + c_ir <= 0,        0 <= x <= x_max_i.

1. Backward pass: the controllable sets ``K_N = [x_end, x_end]`` and
   ``K_i = {x : exists u, rows of i hold, x + 2 d_i u in K_{i+1}}``.
2. Forward pass: from ``x_0`` the largest ``u_i`` that keeps ``x_{i+1}`` in ``K_{i+1}``.

Each stage's problem has two variables, solved here in closed form: a row with ``a > 0``
bounds u from above by the line ``p + q x``, one with ``a < 0`` from below, and a pair of
such lines (or a line and the next set's bounds) bounds x; every bound that does not
depend on the next set is computed for all stages at once. The pass follows toppra's
``TOPPRA.compute_parameterization`` step for step (its ``seidel`` wrapper's variable
bounds of +-1e8, the clamp of ``K_i`` at 0, the start-speed tolerance, the forward
step's shrink and retries), so the two agree to rounding:
``tests/rrs/test_topp_ra.py`` compares them on Hermite approaches and joint splines,
feasible and not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: toppra's bounds on u and x inside its seidel solver wrapper.
_VAR_BOUND = 1e8
#: |a| below this makes a row a bound on x alone (seidel's TINY).
_ZERO = 1e-10
#: toppra's constants: start-speed tolerance, forward-step shrink, retry budget.
_SMALL, _TINY, _MAX_TRIES = 1e-5, 1e-8, 10


@dataclass(frozen=True)
class StageRows:
    """The limits of every gridpoint.

    Attributes:
        a, b, c: Row coefficients, shape (N + 1, R): ``a u + b x + c <= 0``.
        x_max: Upper bound on x per gridpoint, shape (N + 1,) (inf: none).
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c: NDArray[np.float64]
    x_max: NDArray[np.float64]


def _lines(rows: StageRows) -> tuple[NDArray[np.float64], ...]:
    """u-bounding lines ``u <= p + q x`` (upper) and ``u >= p + q x`` (lower), (N + 1, R + 1).

    Rows that do not bound u get +inf / -inf intercepts; one line per side is toppra's
    variable bound on u.
    """
    a, b, c = rows.a, rows.b, rows.c
    n = len(a)
    safe = np.where(np.abs(a) > _ZERO, a, 1.0)
    p, q = -c / safe, -b / safe
    up, lo = a > _ZERO, a < -_ZERO
    big, zero = np.full((n, 1), _VAR_BOUND), np.zeros((n, 1))
    return (np.hstack([np.where(up, q, 0.0), zero]), np.hstack([np.where(up, p, np.inf), big]),
            np.hstack([np.where(lo, q, 0.0), zero]),
            np.hstack([np.where(lo, p, -np.inf), -big]))  # fmt: skip


def _envelope(q: NDArray[np.float64], p: NDArray[np.float64],
              lowest: bool) -> list[list[tuple[float, float]]]:  # fmt: skip
    """Per gridpoint, the lines ``q x + p`` that can be the lowest (``lowest``) or highest
    for some x >= 0: a line another one beats in both slope and intercept is dropped."""
    sign = 1.0 if lowest else -1.0
    qs, ps = sign * q, sign * p
    le = (qs[:, :, None] <= qs[:, None, :]) & (ps[:, :, None] <= ps[:, None, :])
    same = (qs[:, :, None] == qs[:, None, :]) & (ps[:, :, None] == ps[:, None, :])
    first = np.arange(q.shape[1])[:, None] < np.arange(q.shape[1])[None, :]
    beaten = np.any(le & (~same | first), axis=1)  # [i, r]: some r' beats line r
    keep = ~beaten & np.isfinite(p)
    stage, _ = np.nonzero(keep)
    qk, pk = q[keep].tolist(), p[keep].tolist()
    ends = np.cumsum(np.bincount(stage, minlength=len(q))).tolist()
    starts = [0] + ends[:-1]
    return [list(zip(qk[i:j], pk[i:j], strict=True)) for i, j in zip(starts, ends, strict=True)]


def _flat_x_bounds(rows: StageRows) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """[x_lo, x_hi] per gridpoint from ``x_max`` and the rows without u (``b x + c <= 0``)."""
    flat = np.abs(rows.a) <= _ZERO
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -rows.c / rows.b
    x_hi = np.minimum(np.minimum(rows.x_max, _VAR_BOUND),
                      np.min(np.where(flat & (rows.b > 0), bound, np.inf), axis=1))  # fmt: skip
    x_lo = np.max(np.where(flat & (rows.b < 0), bound, 0.0), axis=1)
    bad = np.any(flat & (rows.b == 0) & (rows.c > _ZERO), axis=1)
    return x_lo, np.where(bad, -np.inf, x_hi)


@dataclass(frozen=True)
class _Stages:
    """What both passes read per gridpoint: the envelopes and the x range of the rows."""

    upper: list[list[tuple[float, float]]]
    lower: list[list[tuple[float, float]]]
    x_lo: list[float]
    x_hi: list[float]

    @classmethod
    def build(cls, rows: StageRows) -> _Stages:
        lines = _lines(rows)
        q_up, p_up, q_lo, p_lo = lines
        x_lo, x_hi = _flat_x_bounds(rows)
        # a lower line j stays under every upper line k: (q_j - q_k) x <= p_k - p_j
        dq = q_lo[:, :, None] - q_up[:, None, :]
        dp = p_up[:, None, :] - p_lo[:, :, None]
        finite = np.isfinite(dp)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = dp / dq
        hi = np.minimum(x_hi, np.min(np.where(finite & (dq > 0), ratio, np.inf), axis=(1, 2)))
        lo = np.maximum(x_lo, np.max(np.where(finite & (dq < 0), ratio, -np.inf), axis=(1, 2)))
        bad = np.any(finite & (dq == 0) & (dp < 0), axis=(1, 2))
        return cls(_envelope(q_up, p_up, True), _envelope(q_lo, p_lo, False), lo.tolist(),
                   np.where(bad, -np.inf, hi).tolist())  # fmt: skip


def controllable_sets(stages: _Stages, deltas: list[float], x_end: float) -> NDArray[np.float64]:
    """The controllable sets K, shape (N + 1, 2); NaN from the first empty one backwards.

    ``K_i`` is the x range where a u lies between the lower lines, the upper lines and the
    next set's slab ``k0 <= x + h u <= k1`` (h = 2 d_i): a lower line against the slab's
    top gives ``x (1 + h q) <= k1 - h p``, an upper line against its bottom
    ``x (1 + h q) >= k0 - h p``.
    """
    n = len(deltas)
    sets = np.full((n + 1, 2), np.nan)
    k0 = k1 = float(x_end)
    sets[n] = k0, k1
    for i in range(n - 1, -1, -1):
        h, lo, hi = 2.0 * deltas[i], stages.x_lo[i], stages.x_hi[i]
        for q, p in stages.lower[i]:
            c, r = 1.0 + h * q, k1 - h * p
            if c > 0:
                hi = min(hi, r / c)
            elif c < 0:
                lo = max(lo, r / c)
            elif r < 0:
                return sets
        for q, p in stages.upper[i]:
            c, r = 1.0 + h * q, k0 - h * p
            if c > 0:
                lo = max(lo, r / c)
            elif c < 0:
                hi = min(hi, r / c)
            elif r > 0:
                return sets
        if not lo <= hi + 1e-12 * max(1.0, abs(hi)):
            return sets
        k0, k1 = max(min(lo, hi), 0.0), hi
        sets[i] = k0, k1
    return sets


def forward_pass(stages: _Stages, deltas: list[float], sets: NDArray[np.float64],
                 x_start: float) -> NDArray[np.float64] | None:  # fmt: skip
    """Path velocities sd (N + 1,) of the greedy pass, or None (start not controllable)."""
    if x_start + _SMALL < sets[0, 0] or sets[0, 1] + _SMALL < x_start:
        return None
    k = sets.tolist()
    n = len(deltas)
    xs = [0.0] * (n + 1)
    xs[0] = x = x_start
    i = tries = 0
    while i < n:
        h = 2.0 * deltas[i]
        u_hi = min(min(q * x + p for q, p in stages.upper[i]), (k[i + 1][1] - x) / h)
        u_lo = max(max(q * x + p for q, p in stages.lower[i]), (k[i + 1][0] - x) / h)
        feasible = stages.x_lo[i] - _ZERO <= x <= stages.x_hi[i] + _ZERO
        if not (feasible and u_lo <= u_hi + _ZERO):
            if tries >= _MAX_TRIES:
                return None
            x = xs[i] = max(x - _TINY, 0.999 * x)
            tries += 1
            continue
        tries = 0
        x_next = x + h * u_hi
        x_next = max(x_next - _TINY, 0.9999 * x_next)
        x = xs[i + 1] = min(k[i + 1][1], max(k[i + 1][0], x_next))
        i += 1
    return np.sqrt(np.array(xs))


def solve(rows: StageRows, grid: NDArray[np.float64], sd_start: float,
          sd_end: float) -> NDArray[np.float64] | None:  # fmt: skip
    """Time-optimal path velocities sd at the gridpoints (N + 1,), or None if infeasible.

    Args:
        rows: The limits at every gridpoint.
        grid: Gridpoints (N + 1,), increasing.
        sd_start: Path velocity at s_0.
        sd_end: Path velocity at s_N.
    """
    deltas = np.diff(grid).tolist()
    stages = _Stages.build(rows)
    sets = controllable_sets(stages, deltas, sd_end**2)
    if np.isnan(sets).any():
        return None
    return forward_pass(stages, deltas, sets, sd_start**2)


def interpolated(rows: StageRows, deltas: NDArray[np.float64]) -> StageRows:
    """toppra's *interpolation* discretisation: stage i also holds gridpoint i + 1's rows
    at ``x_{i+1} = x + 2 d_i u`` (u coefficient ``a_{i+1} + 2 d_i b_{i+1}``); the last
    gridpoint repeats its own."""
    h = np.concatenate([2.0 * deltas, [0.0]])[:, None]
    nxt = np.vstack([rows.a[1:], rows.a[-1:]]), np.vstack([rows.b[1:], rows.b[-1:]])
    c_next = np.vstack([rows.c[1:], rows.c[-1:]])
    a = np.hstack([rows.a, nxt[0] + h * nxt[1]])
    a[-1, rows.a.shape[1]:] = rows.a[-1]
    return StageRows(a, np.hstack([rows.b, nxt[1]]), np.hstack([rows.c, c_next]), rows.x_max)


def speed_accel_norm_rows(d1: NDArray[np.float64], d2: NDArray[np.float64], vmax: float,
                          amax: float, normals: NDArray[np.float64]) -> StageRows:  # fmt: skip
    """A path speed norm ``|p'| sd <= vmax`` and an acceleration norm ``|p' u + p'' x| <= amax``
    imposed through the polytope ``n_k . acc <= amax`` of ``normals`` (K, dof), scaled by the
    caller to lie inside the ball; ``d1``, ``d2``: p' and p'' at the gridpoints (N + 1, dof)."""
    speed = np.linalg.norm(d1, axis=1)
    a, b = d1 @ normals.T, d2 @ normals.T
    return StageRows(a, b, np.full_like(a, -amax), (vmax / np.maximum(speed, 1e-12)) ** 2)


def joint_box_rows(d1: NDArray[np.float64], d2: NDArray[np.float64], vlim: NDArray[np.float64],
                   alim: NDArray[np.float64], grid: NDArray[np.float64]) -> StageRows:  # fmt: skip
    """Per-joint ``|q'_j sd| <= v_j`` at the gridpoints and ``|q'_j u + q''_j x| <= a_j`` by
    toppra's default for joint accelerations, the interpolation scheme."""
    with np.errstate(divide="ignore"):
        x_max = np.min((vlim / np.abs(d1)) ** 2, axis=1)
    a, b = np.hstack([d1, -d1]), np.hstack([d2, -d2])
    c = -np.broadcast_to(np.concatenate([alim, alim]), a.shape)
    return interpolated(StageRows(a, b, c, x_max), np.diff(grid))
