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


def test_slerp_is_scipys_slerp() -> None:
    """The closed form against scipy's ``Slerp`` (sign included), far and near ends, both
    hemispheres, unnormalised inputs."""
    from scipy.spatial.transform import Slerp

    rng = np.random.default_rng(0)
    f = np.linspace(0.0, 1.0, 9)
    for scale in (3.0, 1e-3, 1e-7):
        for _ in range(20):
            q0 = Rotation.random(random_state=rng).as_quat() * rng.uniform(0.5, 2.0)
            step = Rotation.from_rotvec(rng.normal(size=3) * scale)
            q1 = (step * Rotation.from_quat(q0)).as_quat() * rng.choice([-1.0, 1.0])
            ref = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))(f).as_quat()
            np.testing.assert_allclose(slerp(q0, q1, f), ref, atol=1e-12)


def test_relative_rotvec_is_scipys() -> None:
    from rrs.core.orientation import relative_rotvec

    rng = np.random.default_rng(4)
    qa = Rotation.random(200, random_state=rng).as_quat() * rng.uniform(0.5, 2.0, (200, 1))
    steps = rng.normal(size=(200, 3)) * np.repeat([3.0, 1e-2, 1e-4, 1e-9], 50)[:, None]
    qb = (Rotation.from_rotvec(steps) * Rotation.from_quat(qa)).as_quat()
    qb *= rng.choice([-1.0, 1.0], (200, 1))
    ref = (Rotation.from_quat(qb) * Rotation.from_quat(qa).inv()).as_rotvec()
    np.testing.assert_allclose(relative_rotvec(qa, qb), ref, atol=1e-12)
