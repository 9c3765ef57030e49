"""The compiled dense check against ``TimeLaw.evaluate`` and the NumPy peak ratios."""

from __future__ import annotations

import numpy as np
import pytest

from rrs.core._topp import TimeLaw
from rrs.core.cubic_spline import SplinePath
from rrs.core.dense_check import dense
from rrs.core.hermite import HermiteCurve, LineCurve


def _law(interval: float, fps: float, rng: np.random.Generator) -> TimeLaw:
    grid = np.linspace(0.0, interval, 20)
    sd = rng.uniform(0.2, 1.5, 20)
    sd[0] = 0.0
    return TimeLaw.build(grid, sd, fps)


def _paths(rng: np.random.Generator) -> list:
    a, b = rng.uniform(-0.3, 0.3, (2, 3))
    tangent = rng.normal(size=3)
    ss = np.cumsum(rng.uniform(0.05, 0.2, 9))
    ss -= ss[0]
    spline = SplinePath(ss, np.cumsum(rng.normal(scale=0.1, size=(9, 6)), axis=0), "not-a-knot")
    return [(HermiteCurve(a, b, tangent / np.linalg.norm(tangent)), 1.0, True),
            (LineCurve(a, b), 1.0, True), (spline, float(ss[-1]), False)]  # fmt: skip


@pytest.mark.parametrize("fps", [20.0, 0.2])  # 0.2: one 5 s period, the uniform stretch
def test_dense_samples_equal_the_numpy_evaluation(fps: float) -> None:
    rng = np.random.default_rng(0)
    for path, interval, cartesian in _paths(rng):
        law = _law(interval, fps, rng)
        times = np.linspace(0.0, law.duration, 97)
        ref = law.evaluate(path, times)
        breaks, coefs = path.piecewise()
        got = dense(law.grid, law.sd, law.t, law.duration, law.delta, law.uniform, times,
                    np.ascontiguousarray(breaks), np.ascontiguousarray(coefs), np.full(6, 0.7),
                    np.full(6, 2.0), cartesian)  # fmt: skip
        for r, g in zip(ref, got[:4], strict=True):
            np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-12)
        vel, acc = ref[2], ref[3]
        if cartesian:
            peaks = np.linalg.norm(vel, axis=1).max() / 0.7, np.linalg.norm(acc, axis=1).max() / 2.0
        else:
            peaks = np.abs(vel).max() / 0.7, np.abs(acc).max() / 2.0
        np.testing.assert_allclose(got[4:], peaks, rtol=1e-12)
        assert law.uniform == (fps < 1.0)
