"""Trajectory checks on hand-made and RRS-synthesised approaches with known figures."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dataset_tools.rain_meta import ActionSpace
from rrs import ApproachState, Reference, RetargetConfig, retarget_ee
from rrs.core.actions import ee_delta_actions
from rrs.core.timing import CartesianLimits
from validators.trajectory import LabelSetTrajectory, TrajectoryTolerances, check_trajectory

SPACE = ActionSpace()
Q = np.array([1.0, 0.0, 0.0, 0.0])  # EE pointing down, constant orientation
X0 = np.array([0.40, 0.10, 0.20])
REF = np.array([[0.45 + 0.01 * i, 0.0, 0.20] for i in range(21)])  # +x at 0.2 m/s (20 Hz)
TOL = TrajectoryTolerances(
    speed=0.5,
    acceleration=3.0,
    fps=20.0,
    workspace_lo=np.array([0.3, -0.2, 0.1]),
    workspace_hi=np.array([0.8, 0.2, 0.4]),
)


def _line(x0: np.ndarray, x1: np.ndarray, steps: int) -> np.ndarray:
    p = x0 + (x1 - x0) * np.linspace(0, 1, steps + 1)[:, None]
    return ee_delta_actions(p, np.tile(Q, (steps + 1, 1)), -1.0, space=SPACE).actions


def _traj(
    actions: np.ndarray, k: int = 5, method: str = "rrs", x0: np.ndarray = X0
) -> LabelSetTrajectory:
    return LabelSetTrajectory("test", np.r_[x0, Q], actions, REF, k, REF[-1], method)


def _verdicts(traj: LabelSetTrajectory, tol: TrajectoryTolerances = TOL) -> dict[str, str]:
    return {k: msg for k, (_, msg) in check_trajectory(traj, tol, SPACE).items()}


def test_rrs_synthesised_approach_passes_every_check() -> None:
    ref_actions = ee_delta_actions(
        np.vstack([REF, REF[-1]]), np.tile(Q, (22, 1)), -1.0, space=SPACE
    ).actions
    reference = Reference(REF, np.tile(Q, (21, 1)), ref_actions, 20.0, 20)
    limits = CartesianLimits(TOL.speed, TOL.acceleration)
    res = retarget_ee(
        reference, ApproachState(X0, Q, -1.0), space=SPACE, config=RetargetConfig(limits=limits)
    )
    assert res.ok, res.reason
    traj = _traj(res.actions[: res.approach_steps], k=res.junction.index)
    out = check_trajectory(traj, TOL, SPACE)
    assert all(msg == "" for _, msg in out.values()), out
    assert out["limits"][0] <= 1.0 + TOL.relative
    assert out["continuity"][0] < np.radians(15)  # Hermite: tangent at the junction


def test_a_line_meets_the_reference_at_an_angle() -> None:
    """x0 -> r_5 is at 45 deg to the reference: a kink for rrs, within theta_max for linear."""
    actions = _line(X0, REF[5], 10)
    tol = dataclasses.replace(TOL, acceleration=10.0)  # the kink is a 4 m/s^2 spike
    angle, msg = check_trajectory(_traj(actions), tol, SPACE)["continuity"]
    assert angle == pytest.approx(np.pi / 4, abs=1e-3)
    assert "tangent angle 45.0 deg > 15.0" in msg
    assert _verdicts(_traj(actions, method="linear"), tol)["continuity"] == ""
    x1 = REF[5] + np.array([-0.001, 0.001, 0.0])  # the same angle over a last step of 1.4 mm
    tiny = np.vstack([_line(X0, x1, 10), _line(x1, REF[5], 1)])
    angle, msg = check_trajectory(_traj(tiny), tol, SPACE)["continuity"]
    assert angle == pytest.approx(np.pi / 4, abs=1e-3) and msg == ""  # below min_step: no verdict
    ratio, msg = check_trajectory(_traj(actions), TOL, SPACE)["limits"]
    # second difference at the junction: |(0.01, 0, 0) - (0.01, -0.01, 0)| * 20^2 = 4 m/s^2
    assert ratio == pytest.approx(4.0 / 3.0, rel=1e-3) and "1.33 x the limit" in msg


def test_gap_speed_saturation_workspace_and_distance_failures() -> None:
    off = REF[5] + np.array([0.0, 0.004, 0.0])
    gap = _verdicts(
        _traj(_line(X0, off, 10), method="linear"), dataclasses.replace(TOL, acceleration=10.0)
    )["continuity"]
    assert "junction gap 4.00 mm" in gap
    fast = _line(X0, REF[5], 2)  # 7 cm per step = 1.41 m/s > 0.5 m/s
    assert "x the limit" in _verdicts(_traj(fast))["limits"]
    edge = check_trajectory(_traj(_line(X0, REF[5], 2)), TOL, SPACE)["saturation"]
    assert edge == (pytest.approx(1.0), "")  # 5 cm per step / 0.05 m per unit: on the box
    assert "|a| = 2.000" in _verdicts(_traj(_line(X0, REF[5], 1)))["saturation"]
    low = dataclasses.replace(TOL, workspace_hi=np.array([0.8, 0.08, 0.4]))
    assert "20.0 mm outside" in _verdicts(_traj(_line(X0, REF[5], 10)), low)["workspace"]
    near = LabelSetTrajectory(
        "t", np.r_[X0, Q], _line(X0, REF[5], 10), REF, 5, X0 + [0.02, 0, 0], "rrs"
    )
    assert "2.0 cm < 3.0 cm" in _verdicts(near)["min_distance"]
