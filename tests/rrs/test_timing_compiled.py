"""The fused numba timing against the same solver round by round (the path without its
``piecewise`` form), on the paths of ``test_topp_ra.py``: the same statuses, rounds,
reasons and durations, samples to 1e-8."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from rrs.core import timing
from rrs.core._jit import HAVE_NUMBA
from rrs.core.hermite import HermiteCurve
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS
from rrs.core.timing import CartesianLimits, JointLimitsVA, TimedPath, TimingConfig

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="no numba")
NUMBA = TimingConfig(solver="numba")
#: The fused rows are summed in loops, the round-by-round ones by BLAS: 1e-16 apart, which
#: TOPP-RA's passes amplify to a few 1e-10 (measured: 2.5e-10 on the peak ratios).
RTOL = 1e-8


class Opaque:
    """A path callable without ``piecewise``: the round-by-round numba path times it."""

    def __init__(self, path: Any, interval: float = 1.0) -> None:
        self.path, self.interval = path, interval

    def __call__(self, s: np.ndarray, order: int = 0) -> np.ndarray:
        return np.asarray(self.path(s, order))


def _same(ref: TimedPath, got: TimedPath) -> None:
    assert (got.status, got.resolves, got.reason) == (ref.status, ref.resolves, ref.reason)
    np.testing.assert_allclose(got.peak_ratio, ref.peak_ratio, rtol=RTOL)
    assert got.duration == ref.duration
    for a, b in ((got.positions, ref.positions), (got.velocities, ref.velocities),
                 (got.accelerations, ref.accelerations), (got.path_s, ref.path_s)):  # fmt: skip
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL)


def test_ee_curves() -> None:
    rng = np.random.default_rng(0)
    statuses = set()
    for _ in range(60):
        start, end = rng.uniform(-0.3, 0.3, (2, 3))
        tangent = rng.normal(size=3)
        curve = HermiteCurve(start, end, tangent / np.linalg.norm(tangent))
        limits = CartesianLimits(speed=rng.uniform(0.2, 0.8), acceleration=rng.uniform(0.5, 3.0))
        v0, v1 = rng.choice([0.0, 0.05]), rng.uniform(0.0, 1.2)
        args = dict(limits=limits, fps=20.0, start_speed=v0, end_speed=v1, config=NUMBA)
        got = timing.time_cartesian_curve(curve, **args)
        _same(timing.time_cartesian_curve(Opaque(curve), **args), got)
        statuses.add((got.status, got.resolves > 0))
    assert len(statuses) >= 3  # timed with and without resolves, and infeasible


@pytest.mark.parametrize("arm", ["panda", "so101"])
def test_joint_splines(arm: str, monkeypatch: pytest.MonkeyPatch) -> None:
    robot = RobotModel.from_spec(PRESETS[arm])
    limits = JointLimitsVA(robot.limits.velocity, robot.limits.acceleration)
    rng = np.random.default_rng(1)
    cases = [(np.cumsum(rng.normal(scale=0.08, size=(12, robot.nq)), axis=0),
              rng.normal(size=robot.nq) if rng.random() < 0.5 else None, rng.uniform(0.0, 1.5))
             for _ in range(30)]  # fmt: skip
    fused = [timing.time_joint_path(w, limits=limits, fps=20.0, end_speed=v, end_tangent=t,
                                    config=NUMBA) for w, t, v in cases]  # fmt: skip
    spline = timing.SplinePath
    monkeypatch.setattr(timing, "SplinePath", lambda *a: Opaque(spline(*a)))
    for (w, t, v), got in zip(cases, fused, strict=True):
        ref = timing.time_joint_path(w, limits=limits, fps=20.0, end_speed=v, end_tangent=t,
                                     config=NUMBA)  # fmt: skip
        _same(ref, got)
