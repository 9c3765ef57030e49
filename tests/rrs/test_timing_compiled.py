"""The fused numba timing against the same solver round by round (the path without its
``piecewise`` form), on the paths of ``test_topp_ra.py``: the same statuses, rounds,
reasons and durations, samples to 1e-8."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from test_topp_ra import ee_cases, joint_cases

from rrs.core import timing
from rrs.core._jit import HAVE_NUMBA
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS
from rrs.core.timing import TimedPath, TimingConfig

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
    statuses = set()
    for curve, args in ee_cases():
        got = timing.time_cartesian_curve(curve, **args, config=NUMBA)
        _same(timing.time_cartesian_curve(Opaque(curve), **args, config=NUMBA), got)
        statuses.add((got.status, got.resolves > 0))
    assert len(statuses) >= 3  # timed with and without resolves, and infeasible


@pytest.mark.parametrize("arm", ["panda", "so101"])
def test_joint_splines(arm: str, monkeypatch: pytest.MonkeyPatch) -> None:
    cases = list(joint_cases(RobotModel.from_spec(PRESETS[arm])))
    fused = [timing.time_joint_path(w, **args, config=NUMBA) for w, args in cases]
    spline = timing.SplinePath
    monkeypatch.setattr(timing, "SplinePath", lambda *a: Opaque(spline(*a)))
    for (w, args), got in zip(cases, fused, strict=True):
        _same(timing.time_joint_path(w, **args, config=NUMBA), got)
