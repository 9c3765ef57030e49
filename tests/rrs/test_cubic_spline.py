"""The compiled cubic spline against SciPy's ``CubicSpline``, the reference.

Coefficients and values with their first two derivatives, on random joint paths of 2 to
40 waypoints with uneven spacing, not-a-knot at both ends or a first derivative given at
the end. Across machines SciPy's LAPACK and the compiled code may round differently: the
tolerance is 1e-12 relative to the path's scale.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from rrs.core.cubic_spline import SplinePath


def _cases() -> Iterator[tuple[np.ndarray, np.ndarray, Any]]:
    rng = np.random.default_rng(3)
    for n in [2, 3, 4, 5, 7, 12, 20, 40] * 6:
        ss = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-3, 0.3, n - 1))])
        waypoints = np.cumsum(rng.normal(scale=0.1, size=(n, 6)), axis=0)
        tangent = rng.normal(size=6)
        bc: Any = "not-a-knot" if rng.random() < 0.5 else ("not-a-knot", (1, tangent))
        yield ss, waypoints, bc


def test_pieces_and_values_are_scipys() -> None:
    kinds = set()
    for ss, waypoints, bc in _cases():
        ref, ours = CubicSpline(ss, waypoints, bc_type=bc), SplinePath(ss, waypoints, bc)
        breaks, coefs = ours.piecewise()
        np.testing.assert_array_equal(breaks, ref.x)
        np.testing.assert_allclose(coefs, ref.c, rtol=1e-12, atol=1e-12 * np.abs(ref.c).max())
        s = np.concatenate([np.linspace(0.0, ss[-1], 33), ss])  # every break, the end included
        for order in range(3):
            want = ref(s, order)
            np.testing.assert_allclose(ours(s, order), want, rtol=1e-12,
                                       atol=1e-12 * np.abs(want).max())  # fmt: skip
        kinds.add((len(ss), isinstance(bc, str)))
    assert (3, True) in kinds and (2, False) in kinds  # SciPy's parabola; the clamped chord


def test_the_end_slope_and_the_interpolation_hold() -> None:
    """The spline meets every waypoint and leaves the last one with the given slope."""
    rng = np.random.default_rng(4)
    ss = np.array([0.0, 0.1, 0.35, 0.4, 0.8])
    waypoints = rng.normal(size=(5, 3))
    slope = np.array([0.3, -1.0, 2.0])
    path = SplinePath(ss, waypoints, ("not-a-knot", (1, slope)))
    np.testing.assert_allclose(path(ss, 0), waypoints, atol=1e-14)
    np.testing.assert_allclose(path(ss[-1:], 1)[0], slope, atol=1e-12)
    # C2 at the inner breaks: the second derivative from both pieces agrees
    left, right = path(ss[1:-1] - 1e-9, 2), path(ss[1:-1] + 1e-9, 2)
    np.testing.assert_allclose(left, right, atol=1e-5)
