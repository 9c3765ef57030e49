"""The dense check of a timed path in one compiled loop (the ``numba`` TOPP-RA's).

TOPP-RA's limits hold at its gridpoints only, so :mod:`rrs.core.timing` samples the timed
path ``check_factor`` times per output period and compares the speeds and accelerations
with the limits. For a path made of cubic pieces (the Hermite approach, the line, the
joint spline) this module does that sampling without NumPy temporaries: per sample the
time law (:meth:`rrs.core._topp.TimeLaw.warp`, then ``path_state``), the piece's value and
first two derivatives by Horner, the chain rule

    v = p'(s) sd r,        a = (p''(s) sd^2 + p'(s) sdd) r^2 + p'(s) sd dr

(``r``, ``dr``: the warp's rate and its derivative) and the peak ratios to the limits.
``tests/rrs/test_dense_check.py`` compares it with ``TimeLaw.evaluate``;
:mod:`rrs.core.timing_compiled` calls it every resolve round.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit


class Piecewise(Protocol):
    """A path of cubic pieces: ``piecewise()`` -> (breaks (m + 1,), coefficients (4, m, dof))
    with piece j equal to ``sum_k c[k, j] (s - breaks[j])^(3 - k)`` (SciPy's ``PPoly``)."""

    def piecewise(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...


@jit
def dense(grid: Any, sd: Any, t: Any, duration: float, delta: float, uniform: bool,
          times: Any, breaks: Any, coefs: Any, vlim: Any, alim: Any,
          cartesian: bool) -> tuple[Any, Any, Any, Any, float, float]:  # fmt: skip
    """Path parameter (n,), positions, velocities and accelerations (n, dof) at ``times``
    (n,), s, and the peak velocity and acceleration ratios to the limits.

    Args:
        grid, sd, t, duration, delta, uniform: The fields of the time law
            (:class:`rrs.core._topp.TimeLaw`).
        times: Sample times, s.
        breaks, coefs: The path's cubic pieces (:class:`Piecewise`).
        vlim, alim: Per-joint limits (dof,), or the speed and acceleration norms (1,).
        cartesian: Whether the limits are norms (EE paths) rather than per joint.
    """
    n, pieces, dof = len(times), coefs.shape[1], coefs.shape[2]
    s_out, pos, vel, acc = np.empty(n), np.empty((n, dof)), np.empty((n, dof)), np.empty((n, dof))
    peak_v = peak_a = 0.0
    for k in range(n):
        if uniform:  # the warp: tau(t) and its first two derivatives
            rate = (duration - delta) / duration
            tau, rate_d = times[k] * rate, 0.0
        else:
            x = min(max(times[k] / duration, 0.0), 1.0)
            tau = times[k] - delta * (3 * x**2 - 2 * x**3)
            rate = 1.0 - delta / duration * 6 * x * (1 - x)
            rate_d = -delta / duration**2 * 6 * (1 - 2 * x)
        tau = min(max(tau, 0.0), t[-1])  # constant path acceleration between gridpoints
        i = min(max(np.searchsorted(t, tau, side="right") - 1, 0), len(t) - 2)
        h = tau - t[i]
        u = (sd[i + 1] - sd[i]) / max(t[i + 1] - t[i], 1e-300)
        s = min(grid[i] + sd[i] * h + 0.5 * u * h**2, grid[-1])
        s_dot, s_ddot = sd[i] + u * h, u
        j = min(max(np.searchsorted(breaks, s, side="right") - 1, 0), pieces - 1)
        z = s - breaks[j]
        v2 = a2 = 0.0
        for d in range(dof):
            c0, c1, c2, c3 = coefs[0, j, d], coefs[1, j, d], coefs[2, j, d], coefs[3, j, d]
            d1 = (3 * c0 * z + 2 * c1) * z + c2
            v_tau = d1 * s_dot
            a_tau = (6 * c0 * z + 2 * c1) * s_dot**2 + d1 * s_ddot
            pos[k, d] = ((c0 * z + c1) * z + c2) * z + c3
            vel[k, d] = v_tau * rate
            acc[k, d] = a_tau * rate**2 + v_tau * rate_d
            if cartesian:
                v2 += vel[k, d] ** 2
                a2 += acc[k, d] ** 2
            else:
                peak_v = max(peak_v, abs(vel[k, d]) / vlim[d])
                peak_a = max(peak_a, abs(acc[k, d]) / alim[d])
        if cartesian:
            peak_v, peak_a = max(peak_v, np.sqrt(v2) / vlim[0]), max(peak_a, np.sqrt(a2) / alim[0])
        s_out[k] = s
    return s_out, pos, vel, acc, peak_v, peak_a
