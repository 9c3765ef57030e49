"""Junction selection (Eq. 7): scores, constraints, statuses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rrs.core.errors import ConfigError
from rrs.core.junction import JunctionStatus, select_junction


def _reference(seed: int, m: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, m)[:, None]
    a, b, c = rng.normal(0, 0.2, (3, 3))
    return 0.5 + a * s + b * s**2 + c * np.sin(2 * s)


def _direct_scores(r: np.ndarray, x0: np.ndarray, d_max: float) -> np.ndarray:
    m = len(r)
    out = np.full(m, np.nan)
    for k in range(1, m - 1):
        t = (r[k + 1] - r[k - 1]) / np.linalg.norm(r[k + 1] - r[k - 1])
        v = (r[k] - x0) / np.linalg.norm(r[k] - x0)
        d = np.linalg.norm(r[k] - x0)
        out[k] = (v @ t) * (1 - d / d_max) * (1 - k / m)
    return out


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    m=st.integers(3, 60),
    offset=st.lists(st.floats(-0.4, 0.4), min_size=3, max_size=3),
    d_max=st.floats(0.05, 1.0),
    theta=st.floats(0.2, 3.0),
    cut=st.floats(0.0, 1.0),
)
def test_scores_constraints_and_argmax(seed, m, offset, d_max, theta, cut) -> None:
    r = _reference(seed, m)
    x0 = r[0] + np.array(offset)
    i_int = int(round(cut * (m - 1)))
    res = select_junction(r, x0, d_max=d_max, theta_max=theta, interaction_index=i_int)
    np.testing.assert_allclose(res.scores, _direct_scores(r, x0, d_max), rtol=1e-9, atol=1e-12)
    k = np.arange(m)
    d = np.linalg.norm(r - x0, axis=1)
    if res.ok:
        ks = res.index
        assert 1 <= ks <= m - 2 and ks < i_int
        assert d[ks] <= d_max
        v = (r[ks] - x0) / d[ks]
        assert v @ res.tangent > np.cos(theta)
        assert res.score == res.scores[ks] == np.max(res.scores[res.admissible])
        np.testing.assert_allclose(res.point, r[ks])
    else:
        assert res.index == -1 and not res.admissible.any() and res.reason
    # admissible is exactly the constraint set, in both directions: every k inside the window,
    # within d_max and aligned is admissible, and no other k is
    window = (k >= 1) & (k < min(i_int, m - 1)) & (d <= d_max)
    cos_vt = np.full(m, -2.0)
    for j in range(1, m - 1):
        t = (r[j + 1] - r[j - 1]) / np.linalg.norm(r[j + 1] - r[j - 1])
        cos_vt[j] = (r[j] - x0) @ t / d[j]
    want = window & (cos_vt > np.cos(theta))
    edge = (np.abs(cos_vt - np.cos(theta)) < 1e-9) | (np.abs(d - d_max) < 1e-12)  # rounding
    np.testing.assert_array_equal(res.admissible[~edge], want[~edge])


def test_far_start_is_rejected_with_distance_reason() -> None:
    r = _reference(0, 30)
    res = select_junction(r, r[5] + [5.0, 0, 0], d_max=0.3)
    assert res.status is JunctionStatus.NONE_WITHIN_DISTANCE
    assert "d_max" in res.reason and np.isnan(res.score)


def test_start_beyond_the_end_is_not_aligned() -> None:
    # straight reference along +x; x0 ahead of it: every v_k points backwards
    r = np.linspace([0.0, 0, 0], [0.2, 0, 0], 20)
    res = select_junction(r, np.array([0.3, 0.0, 0.0]), d_max=1.0)
    assert res.status is JunctionStatus.NONE_ALIGNED
    assert "theta_max" in res.reason


def test_junction_precedes_the_interaction() -> None:
    r = np.linspace([0.0, 0, 0], [0.3, 0, 0], 31)
    x0 = np.array([-0.05, 0.02, 0.0])
    free = select_junction(r, x0, d_max=1.0)
    cut = select_junction(r, x0, d_max=1.0, interaction_index=4)
    assert free.ok and cut.ok and cut.index <= 3
    assert select_junction(r, x0, d_max=1.0, interaction_index=1).status is (
        JunctionStatus.REFERENCE_TOO_SHORT
    )


def test_bad_shapes_raise() -> None:
    with pytest.raises(ConfigError):
        select_junction(np.zeros((5, 2)), np.zeros(3), d_max=0.3)
    with pytest.raises(ConfigError):
        select_junction(np.zeros((5, 3)), np.zeros(3), d_max=-1.0)
