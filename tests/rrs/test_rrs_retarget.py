"""Full retargets: Eq. 10 concatenation, timing at the junction, actions, joint space."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from rrs.core.actions import integrate_ee_delta
from rrs.core.hermite import hermite_curve
from rrs.core.ik import solve_ik
from rrs.core.retarget import reference_speed, retarget_ee
from rrs.core.retarget_joint import retarget_joint
from rrs.core.retarget_types import (
    RETARGET_PRESETS,
    ApproachState,
    Reference,
    RetargetConfig,
    RetargetStatus,
)
from rrs.core.robot import RobotModel
from rrs.core.timing import CartesianLimits, JointLimitsVA

SPACE = ActionSpace()
LIMITS = CartesianLimits(speed=0.5, acceleration=2.0)


def _state(ref: Reference, offset: tuple[float, float, float]) -> ApproachState:
    quat = (Rotation.from_rotvec([0.0, 0.2, 0.3]) * Rotation.from_quat(ref.quats[0])).as_quat()
    return ApproachState(ref.positions[0] + np.array(offset), quat, gripper=-1.0)


@pytest.mark.parametrize("preset", ["rrs", "linear"])
def test_ee_retarget_joins_the_reference(ee_reference: Reference, preset: str) -> None:
    ref = ee_reference
    cfg = RetargetConfig(method=RETARGET_PRESETS[preset].method, limits=LIMITS)
    state = _state(ref, (0.05, -0.08, 0.04))
    res = retarget_ee(ref, state, space=SPACE, config=cfg)
    assert res.status is RetargetStatus.OK, res.reason
    k, n_app = res.junction.index, res.approach_steps
    assert 0 < k < ref.interaction_index
    # Eq. 10: approach then r_{k*+1..M-1}; timed positions likewise
    np.testing.assert_allclose(res.path[cfg.n_steps], ref.positions[k])
    np.testing.assert_array_equal(res.path[cfg.n_steps + 1 :], ref.positions[k + 1 :])
    np.testing.assert_array_equal(res.positions[0], state.position)
    np.testing.assert_array_equal(res.positions[n_app], ref.positions[k])
    np.testing.assert_array_equal(res.positions[n_app + 1 :], ref.positions[k + 1 :])
    # recorded actions reused unchanged after the junction; gripper held on the approach
    np.testing.assert_array_equal(res.actions[n_app:], ref.actions[k:])
    np.testing.assert_array_equal(res.actions[:n_app, 6], state.gripper)
    assert len(res.actions) == len(res.positions)
    # the approach actions integrate from the current pose to the junction pose
    p, q = integrate_ee_delta(state.position, state.quat, res.actions[:n_app], space=SPACE)
    np.testing.assert_allclose(p[-1], ref.positions[k], atol=1e-12)
    ang = (Rotation.from_quat(q[-1]) * Rotation.from_quat(ref.quats[k]).inv()).magnitude()
    assert ang < 1e-9
    # orientation slerps monotonically from the current to the junction orientation
    to_end = (Rotation.from_quat(res.quats[: n_app + 1]).inv() * Rotation.from_quat(
        ref.quats[k])).magnitude()  # fmt: skip
    assert np.all(np.diff(to_end) <= 1e-9)
    assert not res.saturation.saturated
    # speed at the junction matches the reference's there
    v_ref = reference_speed(ref.positions, k, ref.fps)
    v_end = np.linalg.norm(res.timing.velocities[-1])
    assert v_end == pytest.approx(v_ref, rel=1e-6)
    v_last_step = np.linalg.norm(res.positions[n_app] - res.positions[n_app - 1]) * ref.fps
    assert v_last_step == pytest.approx(v_ref, rel=0.25)
    # limits respected on the approach samples
    assert np.max(np.linalg.norm(res.timing.velocities, axis=1)) <= LIMITS.speed * 1.001


def test_rrs_path_is_tangent_continuous_at_the_junction(ee_reference: Reference) -> None:
    ref = ee_reference
    state = _state(ref, (0.05, -0.08, 0.04))
    res = retarget_ee(ref, state, space=SPACE, config=RetargetConfig(limits=LIMITS))
    k, t = res.junction.index, res.junction.tangent
    d1 = hermite_curve(np.array([1.0]), state.position, ref.positions[k], t, order=1)[0]
    ref_tangent = (ref.positions[k + 1] - ref.positions[k - 1]) / np.linalg.norm(
        ref.positions[k + 1] - ref.positions[k - 1]
    )
    np.testing.assert_allclose(d1 / np.linalg.norm(d1), ref_tangent, atol=1e-12)
    v_end = res.timing.velocities[-1]
    assert v_end @ ref_tangent / np.linalg.norm(v_end) > 0.99


def test_no_junction_is_a_status(ee_reference: Reference) -> None:
    state = _state(ee_reference, (2.0, 0.0, 0.0))
    res = retarget_ee(ee_reference, state, space=SPACE, config=RetargetConfig(limits=LIMITS))
    assert res.status is RetargetStatus.NO_JUNCTION and "d_max" in res.reason
    assert res.actions.size == 0


def test_default_limits_come_from_the_reference(ee_reference: Reference) -> None:
    ref = ee_reference
    demo = np.linalg.norm(np.diff(ref.positions, axis=0), axis=1) * ref.fps
    res = retarget_ee(ref, _state(ref, (-0.05, 0.0, 0.05)), space=SPACE)
    assert res.ok, res.reason
    assert np.max(np.linalg.norm(res.timing.velocities, axis=1)) <= demo.max() * 1.001
    # this smooth demo accelerates gently: entering the junction at the reference's speed
    # along the curved approach is out of reach, and that is a status with figures
    res = retarget_ee(ref, _state(ref, (0.05, -0.08, 0.04)), space=SPACE)
    assert res.status is RetargetStatus.TIMING_FAILED
    assert "not reachable" in res.reason and res.actions.size == 0


def test_joint_retarget_ends_on_the_recorded_joints(
    panda: RobotModel, joint_reference: Reference
) -> None:
    ref = joint_reference
    state = _state(ref, (0.05, -0.08, 0.04))
    ik = solve_ik(panda, state.position, state.quat, ref.joints[0])
    assert ik.converged
    state = ApproachState(state.position, state.quat, -1.0, joints=ik.q)
    robot_limits = JointLimitsVA(panda.limits.velocity, panda.limits.acceleration)
    res = retarget_joint(ref, state, panda, config=RetargetConfig(joint_limits=robot_limits))
    assert res.status is RetargetStatus.OK, res.reason
    k, n_app = res.junction.index, res.approach_steps
    np.testing.assert_array_equal(res.joints[0], ik.q)
    np.testing.assert_array_equal(res.joints[n_app], ref.joints[k])
    np.testing.assert_array_equal(res.actions[n_app:], ref.actions[k:])
    np.testing.assert_array_equal(res.actions[:n_app, :7], res.joints[1 : n_app + 1])
    np.testing.assert_array_equal(res.actions[:n_app, 7], -1.0)
    for q in res.joints:
        assert panda.within_limits(q)
    # the joint-space approach follows the Cartesian approach closely
    dev = np.min(np.linalg.norm(res.positions[:n_app, None] - res.path[None], axis=2), axis=1)
    assert np.max(dev) < 0.01
    np.testing.assert_allclose(res.positions[n_app], ref.positions[k], atol=1e-9)
    # it arrives at the speed of the chunk's next step, a_{k*} - a_{k*-1} = q_{k+1} - q_k here
    v_next = float(np.linalg.norm(ref.joints[k + 1] - ref.joints[k])) * ref.fps
    assert np.linalg.norm(res.timing.velocities[-1]) == pytest.approx(v_next, rel=1e-6)
    assert np.all(np.abs(res.timing.velocities) <= panda.limits.velocity * 1.001)


def test_next_best_junction_when_the_best_cannot_be_timed(ee_reference: Reference) -> None:
    """k* is the best admissible junction whose approach TOPP-RA can time (ranked by S_k)."""
    ref = ee_reference
    state = _state(ref, (0.1, 0.1, 0.0))
    one = retarget_ee(ref, state, space=SPACE, config=RetargetConfig(junction_tries=1))
    assert one.status is RetargetStatus.TIMING_FAILED and "not reachable" in one.reason
    res = retarget_ee(ref, state, space=SPACE, config=RetargetConfig(junction_tries=10))
    assert res.ok, res.reason
    best, k = one.junction, res.junction.index
    assert k != best.index and best.admissible[k]
    assert res.junction.score < best.score  # a runner-up by Eq. 7's score
    ranked = np.sort(best.scores[best.admissible])[::-1]
    assert res.junction.score in ranked[:10]
    np.testing.assert_array_equal(res.positions[res.approach_steps], ref.positions[k])
    np.testing.assert_array_equal(res.actions[res.approach_steps :], ref.actions[k:])
    three = retarget_ee(ref, state, space=SPACE, config=RetargetConfig(junction_tries=3))
    assert "and at the 2 next-best junctions" in three.reason
