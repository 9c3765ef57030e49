"""Slerp along the approach."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from rrs.core.orientation import angle_between, slerp


def test_slerp_ends_constant_rate_and_shortest_arc() -> None:
    q0 = Rotation.from_euler("xyz", [np.pi, 0.1, 0.2]).as_quat()
    q1 = Rotation.from_euler("xyz", [np.pi - 0.4, -0.3, 1.0]).as_quat()
    f = np.linspace(0.0, 1.0, 11)
    qs = slerp(q0, q1, f)
    assert angle_between(qs[0], q0) < 1e-12
    assert angle_between(qs[-1], q1) < 1e-9
    steps = angle_between(qs[:-1], qs[1:])
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)
    np.testing.assert_allclose(steps.sum(), angle_between(q0, q1), rtol=1e-9)
    # -q1 is the same orientation: same interpolation
    qs_neg = slerp(q0, -q1, f)
    np.testing.assert_allclose(angle_between(qs, qs_neg), 0.0, atol=1e-9)
