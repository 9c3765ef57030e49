"""The joint approach enters the junction along the recorded commands' joint tangent."""

from __future__ import annotations

import numpy as np
import pytest

from rrs.core.errors import ConfigError
from rrs.core.hermite import hermite_approach
from rrs.core.joint_approach import JointApproach, joint_approach
from rrs.core.orientation import slerp
from rrs.core.retarget_types import RETARGET_PRESETS
from rrs.core.robot import RobotModel

K = 30  # junction frame of the reference
BLEND = 0.05  # m


def _cos(a: np.ndarray, b: np.ndarray) -> float:
    return float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))


@pytest.fixture(scope="module")
def case(panda: RobotModel, reference_joints: np.ndarray) -> dict[str, np.ndarray]:
    """A Hermite approach from another posture to the reference's frame K."""
    q = reference_joints
    x = np.array([panda.fk(qi)[0] for qi in q])
    qj = q[K]
    q_start = q[5] + np.array([0.25, -0.1, -0.3, 0.1, 0.3, 0.0, -0.2])
    x0, quat0 = panda.fk(q_start)
    tangent_x = (x[K + 1] - x[K - 1]) / np.linalg.norm(x[K + 1] - x[K - 1])
    pts = hermite_approach(x0, x[K], tangent_x, 20)
    quats = slerp(quat0, panda.fk(qj)[1], np.linspace(0.0, 1.0, len(pts), dtype=np.float64))
    dq_ds = (q[K + 1] - q[K - 1]) / np.linalg.norm(x[K + 1] - x[K - 1])
    return {"pts": pts, "quats": quats, "q_start": q_start, "qj": qj, "dq_ds": dq_ds}


def _approach(panda: RobotModel, c: dict[str, np.ndarray], **kw: object) -> JointApproach:
    return joint_approach(panda, c["pts"], c["quats"], c["q_start"], c["qj"], **kw)  # type: ignore[arg-type]


def test_blend_enters_the_junction_along_the_reference_tangent(
    panda: RobotModel, case: dict[str, np.ndarray]
) -> None:
    plain = _approach(panda, case)
    blended = _approach(panda, case, end_tangent=case["dq_ds"], blend_length=BLEND)
    assert plain.converged and blended.converged
    before = _cos(plain.joints[-1] - plain.joints[-2], case["dq_ds"])
    after = _cos(blended.joints[-1] - blended.joints[-2], case["dq_ds"])
    assert before < 0.8 and after > 0.9, (before, after)  # measured: 0.69 -> 0.93
    np.testing.assert_array_equal(blended.joints[0], case["q_start"])
    np.testing.assert_array_equal(blended.joints[-1], case["qj"])
    # farther than BLEND from the junction, the waypoints are the plain IK solutions
    left = np.concatenate([np.cumsum(np.linalg.norm(np.diff(case["pts"], axis=0),
                                                    axis=1)[::-1])[::-1], [0.0]])  # fmt: skip
    far = left >= BLEND
    assert far.sum() >= 5 and (~far).sum() >= 3
    np.testing.assert_array_equal(blended.joints[far], plain.joints[far])
    assert blended.blend is not None and np.all(blended.blend[far] == 0.0)
    assert blended.blend[-1] == 1.0 and np.all(np.diff(blended.blend) >= 0.0)
    # the EE leaves the Cartesian approach only by millimetres
    ee = np.array([panda.fk(qi)[0] for qi in blended.joints])
    assert np.max(np.linalg.norm(ee - case["pts"], axis=1)) < 0.005


def test_no_blend_without_a_tangent_or_a_length(
    panda: RobotModel, case: dict[str, np.ndarray]
) -> None:
    plain = _approach(panda, case)
    for kw in ({"end_tangent": case["dq_ds"]}, {"blend_length": BLEND}):
        other = _approach(panda, case, **kw)
        np.testing.assert_array_equal(other.joints, plain.joints)
        assert other.blend is None
    with pytest.raises(ConfigError, match="end_tangent"):
        _approach(panda, case, end_tangent=case["dq_ds"][:5], blend_length=BLEND)


def test_only_the_tangent_approach_blends() -> None:
    """The linear ablation ends off the reference's tangent: blending onto it would pull
    the EE off the line (on the Panda joint demo 205 of 306 candidates failed the IK
    residual with a blend, 63 label sets without, 9 with)."""
    assert RETARGET_PRESETS["rrs"].joint_blend == BLEND
    assert RETARGET_PRESETS["linear"].joint_blend == 0.0


def test_a_blend_that_leaves_the_approach_is_shortened_until_it_holds(
    panda: RobotModel, case: dict[str, np.ndarray]
) -> None:
    """Over the whole approach the tangent line pulls the EE centimetres off the Cartesian
    approach; with a tolerance the blend is halved until every waypoint is within it."""
    left = np.concatenate([np.cumsum(np.linalg.norm(np.diff(case["pts"], axis=0),
                                                    axis=1)[::-1])[::-1], [0.0]])  # fmt: skip
    whole = float(left[0])

    def off(ja: object) -> float:
        ee = np.array([panda.fk(qi)[0] for qi in ja.joints])  # type: ignore[attr-defined]
        return float(np.max(np.linalg.norm(ee - case["pts"], axis=1)))

    loose = _approach(panda, case, end_tangent=case["dq_ds"], blend_length=whole)
    tight = _approach(panda, case, end_tangent=case["dq_ds"], blend_length=whole,
                      blend_tolerance=0.003)  # fmt: skip
    assert off(loose) > 0.003 and off(tight) <= 0.003, (off(loose), off(tight))
    assert tight.blend is not None and loose.blend is not None
    assert 0 < np.count_nonzero(tight.blend) < np.count_nonzero(loose.blend)
    np.testing.assert_array_equal(tight.joints[-1], case["qj"])
    # none holds: no blend, the IK solutions on the approach (their nullspace postures
    # were still drawn toward the tangent line)
    none = _approach(panda, case, end_tangent=case["dq_ds"], blend_length=whole,
                     blend_tolerance=1e-9)  # fmt: skip
    assert none.blend is None and off(none) < 1e-3
