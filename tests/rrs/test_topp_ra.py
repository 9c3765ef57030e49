"""Our TOPP-RA solver (``TimingConfig(solver="numba")``, the default) against toppra, the
reference.

Same verdicts, durations within 1e-6 relative and samples within 1e-6 of the path's units,
on Hermite approaches (the EE paths RRS times) and joint splines of both arms' limits, with
start and end speeds that toppra can and cannot meet. The numba solver is compared where
numba is installed (it is a dependency).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from rrs.core import topp_ra
from rrs.core.errors import ConfigError
from rrs.core.hermite import HermiteCurve
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS
from rrs.core.timing import (
    CartesianLimits,
    JointLimitsVA,
    TimedPath,
    TimingConfig,
    TimingStatus,
    _solver,
    time_cartesian_curve,
    time_joint_path,
)
from rrs.core.topp_rows import StageRows

FPS = 20.0
TOPPRA = TimingConfig(solver="toppra")
OURS = TimingConfig(solver="numba")
pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None, reason="no numba")


def _same(ref: TimedPath, got: TimedPath) -> None:
    assert got.status is ref.status, (ref.reason, got.reason)
    if ref.status is TimingStatus.INFEASIBLE:
        assert got.reason == ref.reason  # toppra explains both
    if not ref.ok:
        np.testing.assert_allclose(got.peak_ratio, ref.peak_ratio, rtol=1e-6)
        return
    assert got.resolves == ref.resolves
    assert got.duration == pytest.approx(ref.duration, rel=1e-6)
    np.testing.assert_allclose(got.positions, ref.positions, atol=1e-6)
    np.testing.assert_allclose(got.velocities, ref.velocities, atol=1e-5)


def ee_cases() -> Iterator[tuple[HermiteCurve, dict[str, Any]]]:
    """60 Hermite approaches with limits and end speeds, some of them unreachable."""
    rng = np.random.default_rng(0)
    for _ in range(60):
        start, end = rng.uniform(-0.3, 0.3, (2, 3))
        tangent = rng.normal(size=3)
        curve = HermiteCurve(start, end, tangent / np.linalg.norm(tangent))
        limits = CartesianLimits(speed=rng.uniform(0.2, 0.8), acceleration=rng.uniform(0.5, 3.0))
        v0, v1 = rng.choice([0.0, 0.05]), rng.uniform(0.0, 1.2)
        yield curve, dict(limits=limits, fps=FPS, start_speed=v0, end_speed=v1)


def joint_cases(robot: RobotModel) -> Iterator[tuple[np.ndarray, dict[str, Any]]]:
    """30 random joint paths of the arm with end speeds and, for some, end tangents."""
    limits = JointLimitsVA(robot.limits.velocity, robot.limits.acceleration)
    rng = np.random.default_rng(1)
    for _ in range(30):
        waypoints = np.cumsum(rng.normal(scale=0.08, size=(12, robot.nq)), axis=0)
        tangent = rng.normal(size=robot.nq) if rng.random() < 0.5 else None
        yield waypoints, dict(limits=limits, fps=FPS, end_speed=rng.uniform(0.0, 1.5),
                              end_tangent=tangent)  # fmt: skip


def test_ee_approaches_match_toppra() -> None:
    statuses = set()
    for curve, args in ee_cases():
        ref = time_cartesian_curve(curve, **args, config=TOPPRA)
        _same(ref, time_cartesian_curve(curve, **args, config=OURS))
        statuses.add(ref.status)
    assert {TimingStatus.OK, TimingStatus.INFEASIBLE} <= statuses


@pytest.mark.parametrize("arm", ["panda", "so101"])
def test_joint_splines_match_toppra(arm: str) -> None:
    resolved = 0
    for waypoints, args in joint_cases(RobotModel.from_spec(PRESETS[arm])):
        ref = time_joint_path(waypoints, **args, config=TOPPRA)
        _same(ref, time_joint_path(waypoints, **args, config=OURS))
        resolved += ref.resolves > 0
    assert resolved > 0  # the shrink-and-resolve rounds are compared too


def test_controllable_sets_of_a_single_speed_bound_are_the_braking_limit() -> None:
    """x <= 1 everywhere and |u| <= 1: K_i's top is min(1, x_end + 2 (s_N - s_i))."""
    grid = np.linspace(0.0, 2.0, 11)
    rows = StageRows(a=np.tile([[1.0, -1.0]], (11, 1)), b=np.zeros((11, 2)),
                     c=-np.ones((11, 2)), x_max=np.ones(11))  # fmt: skip
    sd = topp_ra.solve(rows, grid, 0.0, 0.0)
    assert sd is not None
    expect = np.sqrt(np.minimum(2.0 * grid, 2.0 * (2.0 - grid)).clip(0.0, 1.0))
    np.testing.assert_allclose(sd, expect, atol=1e-3)  # toppra's forward shrink: 1e-4 a step


def test_unknown_solver_lists_the_choices() -> None:
    with pytest.raises(ConfigError, match="numba"):
        TimingConfig(solver="numpy")  # the NumPy solver was the numba one, uncompiled


def test_the_default_is_the_compiled_solver() -> None:
    """``auto`` resolves to numba where it is installed: the default timing is numba's."""
    assert _solver(TimingConfig()) == "numba"
    timed = 0
    for waypoints, args in joint_cases(RobotModel.from_spec(PRESETS["so101"])):
        default = time_joint_path(waypoints, **args)
        ours = time_joint_path(waypoints, **args, config=OURS)
        assert np.array_equal(default.positions, ours.positions)
        timed += default.ok
    assert timed > 0
