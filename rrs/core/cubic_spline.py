"""SciPy's ``CubicSpline`` through joint waypoints, compiled: the joint paths RRS times.

The spline's first derivatives ``s_i`` at the breaks solve the tridiagonal system of C2
continuity (rows 1 .. n-2)

    dx_i s_{i-1} + 2 (dx_{i-1} + dx_i) s_i + dx_{i-1} s_{i+1}
        = 3 (dx_i m_{i-1} + dx_{i-1} m_i),          m_i = (y_{i+1} - y_i) / dx_i,

closed by *not-a-knot* at the start (the third derivative is continuous at ``x_1``) and
not-a-knot or a given first derivative at the end; with two breaks both ends take the
chord's slope. The system is solved as LAPACK's ``dgtsv`` solves it (Gaussian elimination
with partial pivoting), which is what ``scipy.linalg.solve_banded`` calls, and the pieces
and their evaluation follow ``CubicHermiteSpline`` and ``PPoly`` operation by operation, so
the numbers are SciPy's: ``tests/rrs/test_cubic_spline.py`` checks them to 1e-12 (and bit
for bit on the machine it runs on). Three breaks with not-a-knot at both ends (a parabola,
solved by SciPy with a dense LU) are left to SciPy.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit
from rrs.core._optional import require


@jit
def _gtsv(dl: Any, d: Any, du: Any, b: Any) -> bool:
    """Solve the tridiagonal system in place (``b`` (n, k) becomes x), as LAPACK's ``dgtsv``;
    False where it is singular."""
    n = len(d)
    for i in range(n - 1):
        if abs(d[i]) >= abs(dl[i]):  # no row interchange
            if d[i] == 0.0:
                return False
            fact = dl[i] / d[i]
            d[i + 1] = d[i + 1] - fact * du[i]
            for j in range(b.shape[1]):
                b[i + 1, j] = b[i + 1, j] - fact * b[i, j]
            dl[i] = 0.0
        else:  # interchange rows i and i + 1
            fact = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - fact * temp
            if i < n - 2:
                dl[i] = du[i + 1]
                du[i + 1] = -fact * dl[i]
            du[i] = temp
            for j in range(b.shape[1]):
                temp = b[i, j]
                b[i, j] = b[i + 1, j]
                b[i + 1, j] = temp - fact * b[i + 1, j]
    if d[n - 1] == 0.0:
        return False
    for j in range(b.shape[1]):
        b[n - 1, j] = b[n - 1, j] / d[n - 1]
        if n > 1:
            b[n - 2, j] = (b[n - 2, j] - du[n - 2] * b[n - 1, j]) / d[n - 2]
        for i in range(n - 3, -1, -1):
            b[i, j] = (b[i, j] - du[i] * b[i + 1, j] - dl[i] * b[i + 2, j]) / d[i]
    return True


@jit
def _coefficients(x: Any, y: Any, clamp_end: bool, end_slope: Any) -> tuple[bool, Any]:
    """(solved, c (4, n - 1, dof)): the pieces ``sum_k c[k, j] (s - x_j)^(3 - k)``."""
    n, dof = y.shape
    dx = np.diff(x)
    slope = np.empty((n - 1, dof))
    for i in range(n - 1):
        for j in range(dof):
            slope[i, j] = (y[i + 1, j] - y[i, j]) / dx[i]
    dl, d, du, b = np.zeros(n - 1), np.zeros(n), np.zeros(n - 1), np.empty((n, dof))
    for i in range(1, n - 1):
        d[i] = 2 * (dx[i - 1] + dx[i])
        for j in range(dof):
            b[i, j] = 3 * (dx[i] * slope[i - 1, j] + dx[i - 1] * slope[i, j])
    for i in range(1, n - 1):
        du[i] = dx[i - 1]
    for i in range(n - 2):
        dl[i] = dx[i + 1]
    if n == 2:  # both ends: the chord's slope (or the given end slope)
        d[0], du[0], b[0] = 1.0, 0.0, slope[0]
    else:  # not-a-knot start
        span = x[2] - x[0]
        d[0], du[0] = dx[1], span
        for j in range(dof):
            b[0, j] = ((dx[0] + 2 * span) * dx[1] * slope[0, j] + dx[0] ** 2 * slope[1, j]) / span
    if clamp_end:
        d[n - 1], dl[n - 2] = 1.0, 0.0
        b[n - 1] = end_slope
    elif n == 2:
        d[1], dl[0], b[1] = 1.0, 0.0, slope[0]
    else:  # not-a-knot end
        span = x[n - 1] - x[n - 3]
        d[n - 1], dl[n - 2] = dx[n - 3], span
        last, prev = dx[n - 2], dx[n - 3]
        for j in range(dof):
            end = last**2 * slope[n - 3, j] + (2 * span + last) * prev * slope[n - 2, j]
            b[n - 1, j] = end / span
    c = np.empty((4, n - 1, dof))
    if not _gtsv(dl, d, du, b):
        return False, c
    for i in range(n - 1):
        for j in range(dof):
            t = (b[i, j] + b[i + 1, j] - 2 * slope[i, j]) / dx[i]
            c[0, i, j] = t / dx[i]
            c[1, i, j] = (slope[i, j] - b[i, j]) / dx[i] - t
            c[2, i, j] = b[i, j]
            c[3, i, j] = y[i, j]
    return True, c


@jit
def _evaluate(x: Any, c: Any, s: Any, order: int) -> Any:
    """The pieces' ``order``-th derivative at s (k,) -> (k, dof), as ``PPoly.__call__``."""
    out = np.empty((len(s), c.shape[2]))
    last = len(x) - 2
    for q in range(len(s)):
        i = min(max(np.searchsorted(x, s[q], side="right") - 1, 0), last)
        t = s[q] - x[i]
        for j in range(c.shape[2]):
            res, z = 0.0, 1.0
            for kp in range(4):  # from the constant term up, z = t^(kp - order)
                if kp < order:
                    continue
                pre = 1.0
                for k in range(kp, kp - order, -1):
                    pre *= k
                res = res + c[3 - kp, i, j] * z * pre
                if kp < 3:
                    z *= t
            out[q, j] = res
    return out


class SplinePath:
    """The cubic spline through ``waypoints`` (N, dof) at ``ss`` (N,), increasing.

    ``bc_type`` is ``"not-a-knot"`` or ``("not-a-knot", (1, slope))`` with ``slope`` (dof,)
    the end's first derivative, as for SciPy. ``path(s, order)`` gives the value or a
    derivative; :meth:`piecewise` the breaks and coefficients.
    """

    def __init__(self, ss: NDArray[np.float64], waypoints: NDArray[np.float64], bc_type: Any):
        x = np.ascontiguousarray(ss, dtype=float)
        y = np.ascontiguousarray(waypoints, dtype=float)
        clamp = not isinstance(bc_type, str)
        end = np.ascontiguousarray(bc_type[1][1] if clamp else np.zeros(y.shape[1]), dtype=float)
        solved = False
        if len(x) != 3 or clamp:
            solved, c = _coefficients(x, y, clamp, end)
        if not solved:  # the parabola, or a singular system: SciPy's own words
            c = np.asarray(require("scipy.interpolate").CubicSpline(x, y, bc_type=bc_type).c)
        self._x, self._c = x, c

    def __call__(self, s: NDArray[np.float64], order: int = 0) -> NDArray[np.float64]:
        s_arr = np.ascontiguousarray(s, dtype=float)
        out: NDArray[np.float64] = _evaluate(self._x, self._c, s_arr.ravel(), int(order))
        return out.reshape(s_arr.shape + (self._c.shape[2],))

    def piecewise(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Breaks (m + 1,) and coefficients (4, m, dof) of the cubic pieces."""
        return self._x, self._c
