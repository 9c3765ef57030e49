"""The compiled IK steps against the formulas, written here with NumPy's pseudo-inverse.

Where numba is installed the steps are compiled (numba calls SciPy's LAPACK, NumPy its
own), so the comparison is to 1e-10 rad, not bit for bit.
"""

from __future__ import annotations

import numpy as np
import pytest

from rrs.core.ik_steps import full_step, reduced_step

DAMP, W, GAIN = 1e-2, 0.5, 0.1
OPEN = np.full(7, -10.0), np.full(7, 10.0)


def _dls(jac: np.ndarray, err: np.ndarray) -> np.ndarray:
    return jac.T @ np.linalg.solve(jac @ jac.T + DAMP**2 * np.eye(len(jac)), err)


def _null(jac: np.ndarray) -> np.ndarray:
    return np.eye(jac.shape[1]) - np.linalg.pinv(jac) @ jac


def _full(jac: np.ndarray, err: np.ndarray, q: np.ndarray, posture: np.ndarray) -> np.ndarray:
    jw = np.diag([1.0, 1.0, 1.0, W, W, W]) @ jac
    return _dls(jw, err) + _null(jw) @ (GAIN * (posture - q))


@pytest.mark.parametrize("seed", range(5))
def test_full_step_is_the_weighted_dls_with_the_posture_pull(seed: int) -> None:
    rng = np.random.default_rng(seed)
    jac, err = rng.normal(size=(6, 7)), rng.normal(scale=0.05, size=6)
    q, posture = rng.normal(size=7), rng.normal(size=7)
    got = full_step(jac, err, q, posture, *OPEN, DAMP, W, GAIN)
    np.testing.assert_allclose(got, _full(jac, err, q, posture), atol=1e-10)


def test_a_joint_on_its_limit_stepping_outward_is_frozen() -> None:
    rng = np.random.default_rng(7)
    jac, err, q = rng.normal(size=(6, 7)), rng.normal(scale=0.05, size=6), np.zeros(7)
    free = _full(jac, err, q, q)
    j = int(np.argmax(np.abs(free)))
    lower, upper = OPEN[0].copy(), OPEN[1].copy()
    (upper if free[j] > 0 else lower)[j] = 0.0  # joint j rests on the limit it steps toward
    got = full_step(jac, err, q, q, lower, upper, DAMP, W, GAIN)
    frozen = jac.copy()
    frozen[:, j] = 0.0
    assert got[j] == 0.0
    np.testing.assert_allclose(got, _full(frozen, err, q, q), atol=1e-10)


def test_reduced_step_solves_the_position_and_rotates_in_its_nullspace() -> None:
    rng = np.random.default_rng(3)
    jac, q = rng.normal(size=(6, 5)), np.zeros(5)
    dp, dr = np.array([0.01, -0.02, 0.005]), np.array([0.1, 0.0, -0.2])
    dq, gain = reduced_step(jac, dp, dr, q, OPEN[0][:5], OPEN[1][:5], DAMP, W)
    jp, jr = jac[:3], W * jac[3:]
    dq_p = _dls(jp, dp)
    null = _null(jp)
    z = _dls(jr @ null, W * dr - jr @ dq_p)
    np.testing.assert_allclose(dq, dq_p + null @ z, atol=1e-10)
    assert gain == pytest.approx(np.linalg.norm(jac[3:] @ null @ z), rel=1e-9)
