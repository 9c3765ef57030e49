"""Hermite approach (Eq. 8-9) invariants and the straight-line ablation."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rrs.core.hermite import hermite_approach, hermite_curve, linear_approach

vec = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    return v / n if n > 1e-3 else np.array([1.0, 0.0, 0.0])


@settings(max_examples=80, deadline=None)
@given(x0=vec, r=vec, t=vec, n=st.integers(1, 50))
def test_endpoints_and_tangents(x0, r, t, n) -> None:
    t = _unit(t)
    pts = hermite_approach(x0, r, t, n)
    assert pts.shape == (n + 1, 3)
    np.testing.assert_array_equal(pts[0], x0)
    np.testing.assert_array_equal(pts[-1], r)
    ends = np.array([0.0, 1.0])
    np.testing.assert_allclose(hermite_curve(ends, x0, r, t)[[0, 1]], [x0, r], atol=1e-12)
    d = hermite_curve(ends, x0, r, t, order=1)
    length = np.linalg.norm(r - x0)
    np.testing.assert_allclose(d[0], r - x0, atol=1e-12)  # C'(0) = D0
    np.testing.assert_allclose(d[1], length * t, atol=1e-12)  # C'(1) = L t: parallel to t
    # samples are C(i / n)
    np.testing.assert_allclose(pts, hermite_curve(np.arange(n + 1) / n, x0, r, t), atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(x0=vec, r=vec, t=vec)
def test_derivatives_match_finite_differences(x0, r, t) -> None:
    t = _unit(t)
    u = np.linspace(0.05, 0.95, 7)
    h = 1e-6
    for order in (1, 2):
        lo = hermite_curve(u - h, x0, r, t, order=order - 1)
        hi = hermite_curve(u + h, x0, r, t, order=order - 1)
        np.testing.assert_allclose(
            (hi - lo) / (2 * h), hermite_curve(u, x0, r, t, order=order), atol=1e-5
        )


def test_equation_8_by_hand() -> None:
    x0, r, t = np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    # u = 0.5: h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = -0.125; D0 = r, D1 = 1 * t
    np.testing.assert_allclose(
        hermite_curve(np.array([0.5]), x0, r, t)[0], 0.125 * r + 0.5 * r - 0.125 * t
    )


def test_linear_is_straight_and_even() -> None:
    pts = linear_approach(np.zeros(3), np.array([0.3, 0.0, 0.4]), 10)
    steps = np.diff(pts, axis=0)
    np.testing.assert_allclose(steps, np.tile([0.03, 0.0, 0.04], (10, 1)), atol=1e-12)
