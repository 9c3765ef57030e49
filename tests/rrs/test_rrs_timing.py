"""TOPP-RA timing: limits hold densely, ends are where they must be, failures are statuses."""

from __future__ import annotations

import numpy as np
import pytest

from rrs.core.robot import PANDA_HOME, RobotModel
from rrs.core.timing import (
    CartesianLimits,
    JointLimitsVA,
    TimingConfig,
    TimingStatus,
    time_cartesian_path,
    time_joint_path,
)

CART = CartesianLimits(speed=0.3, acceleration=1.0)


def _curve(n: int = 15) -> np.ndarray:
    u = np.linspace(0.0, 1.0, n)
    return np.stack([0.3 * u, 0.2 * u**2, 0.1 * np.sin(3 * u)], axis=1)


def _fd(x: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    return np.diff(x, axis=0) * fps, np.diff(x, n=2, axis=0) * fps**2


def test_cartesian_limits_hold_on_an_independent_dense_resampling() -> None:
    res = time_cartesian_path(_curve(), limits=CART, fps=2000.0, start_speed=0.1, end_speed=0.2)
    assert res.status is TimingStatus.OK
    vel, acc = _fd(res.positions, 2000.0)
    assert np.max(np.linalg.norm(vel, axis=1)) <= CART.speed * 1.01
    assert np.max(np.linalg.norm(acc, axis=1)) <= CART.acceleration * 1.05
    # the analytic velocities agree with the finite differences
    mid = 0.5 * (res.velocities[1:] + res.velocities[:-1])
    np.testing.assert_allclose(vel, mid, atol=2e-3)


def test_cartesian_ends_speeds_and_whole_periods() -> None:
    w = _curve()
    res = time_cartesian_path(w, limits=CART, fps=20.0, start_speed=0.1, end_speed=0.2)
    assert res.ok
    np.testing.assert_array_equal(res.positions[[0, -1]], w[[0, -1]])
    speeds = np.linalg.norm(res.velocities[[0, -1]], axis=1)
    np.testing.assert_allclose(speeds, [0.1, 0.2], rtol=1e-6)
    n = len(res.times) - 1
    assert res.duration == pytest.approx(n / 20.0)
    np.testing.assert_allclose(res.times, np.arange(n + 1) / 20.0)
    # the end velocity points along the path's end tangent
    tangent = (w[-1] - w[-2]) / np.linalg.norm(w[-1] - w[-2])
    assert res.velocities[-1] @ tangent / speeds[1] > 0.99


def test_straight_line_is_time_optimal() -> None:
    # rest to rest on a line: accelerate, cruise, brake; T = L/v + v/a (a inscribed by 1/1.13)
    length = 0.4
    w = np.linspace([0.0, 0.0, 0.0], [length, 0.0, 0.0], 5)
    res = time_cartesian_path(w, limits=CART, fps=1000.0)
    a_eff = CART.acceleration / 1.13
    assert res.duration == pytest.approx(length / CART.speed + CART.speed / a_eff, rel=0.03)
    assert res.duration >= length / CART.speed + CART.speed / CART.acceleration


def test_joint_path_at_rest_respects_limits_at_500hz() -> None:
    panda = RobotModel.panda()
    lim = JointLimitsVA(panda.limits.velocity, panda.limits.acceleration)
    q0 = np.array(PANDA_HOME)
    w = np.linspace(q0, q0 + 0.6, 7) + 0.1 * np.sin(np.linspace(0.0, 3.0, 7))[:, None]
    for fps in (20.0, 500.0):
        res = time_joint_path(w, limits=lim, fps=fps)
        assert res.ok
        np.testing.assert_array_equal(res.positions[[0, -1]], w[[0, -1]])
        np.testing.assert_allclose(res.velocities[[0, -1]], 0.0, atol=1e-9)
        assert len(res.times) - 1 == round(res.duration * fps)
    vel, acc = _fd(res.positions, 500.0)
    assert np.all(np.abs(vel) <= lim.velocity * 1.01)
    assert np.all(np.abs(acc) <= lim.acceleration * 1.05)


def test_infeasible_start_speed_is_a_status() -> None:
    res = time_cartesian_path(_curve(), limits=CART, fps=20.0, start_speed=0.5)
    assert res.status is TimingStatus.INFEASIBLE
    assert "start" in res.reason
    assert res.positions.shape == (0, 3)


def test_degenerate_path_is_a_status() -> None:
    res = time_cartesian_path(np.ones((4, 3)), limits=CART, fps=20.0)
    assert res.status is TimingStatus.DEGENERATE_PATH


def test_overshoot_between_gridpoints_is_shrunk_and_resolved() -> None:
    # a sharp corner: at toppra's gridpoints the limits hold, between them they do not
    w = np.array([[0, 0, 0], [0.1, 0, 0], [0.12, 0.02, 0], [0.12, 0.12, 0], [0.2, 0.15, 0.0]])
    strict = TimingConfig(grid_points=10, max_resolves=0)
    res = time_cartesian_path(w, limits=CART, fps=20.0, config=strict)
    assert res.status is TimingStatus.LIMITS_EXCEEDED
    assert res.peak_ratio[1] > 1.0
    res = time_cartesian_path(w, limits=CART, fps=20.0, config=TimingConfig(grid_points=10))
    assert res.ok and res.resolves >= 1
    assert max(res.peak_ratio) <= 1.0 + 1e-3
    fine = time_cartesian_path(w, limits=CART, fps=2000.0, config=TimingConfig(grid_points=10))
    _, acc = _fd(fine.positions, 2000.0)
    assert np.max(np.linalg.norm(acc, axis=1)) <= CART.acceleration * 1.05


def test_analytic_hermite_curve_is_timed_exactly_on_the_curve() -> None:
    from rrs.core.hermite import HermiteCurve, LineCurve, hermite_curve
    from rrs.core.timing import time_cartesian_curve

    x0, r, t = np.array([0.4, 0.1, 0.3]), np.array([0.55, -0.05, 0.12]), np.array([0.0, 0, -1])
    res = time_cartesian_curve(HermiteCurve(x0, r, t), limits=CART, fps=20.0, end_speed=0.15)
    assert res.ok
    np.testing.assert_allclose(res.positions, hermite_curve(res.path_s, x0, r, t), atol=1e-12)
    assert res.path_s[0] == 0.0 and res.path_s[-1] == pytest.approx(1.0)
    assert np.all(np.diff(res.path_s) > 0)
    v_end = res.velocities[-1]
    assert np.linalg.norm(v_end) == pytest.approx(0.15, rel=1e-6)
    assert v_end @ t / np.linalg.norm(v_end) == pytest.approx(1.0)
    fine = time_cartesian_curve(HermiteCurve(x0, r, t), limits=CART, fps=2000.0, end_speed=0.15)
    vel, acc = _fd(fine.positions, 2000.0)
    assert np.max(np.linalg.norm(vel, axis=1)) <= CART.speed * 1.01
    assert np.max(np.linalg.norm(acc, axis=1)) <= CART.acceleration * 1.05
    line = time_cartesian_curve(LineCurve(x0, r), limits=CART, fps=20.0)
    offsets = np.cross(line.positions - x0, (r - x0) / np.linalg.norm(r - x0))
    np.testing.assert_allclose(offsets, 0.0, atol=1e-12)
    assert time_cartesian_curve(LineCurve(x0, x0), limits=CART, fps=20.0).status is (
        TimingStatus.DEGENERATE_PATH
    )
