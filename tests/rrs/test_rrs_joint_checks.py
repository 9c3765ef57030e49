"""Joint-absolute retargets against the checker's own reading of them (validators)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rrs.core.ik import solve_ik
from rrs.core.retarget_joint import retarget_joint
from rrs.core.retarget_types import ApproachState, Reference, RetargetConfig, RetargetStatus
from rrs.core.robot import RobotModel
from rrs.core.timing import JointLimitsVA
from validators.joint_trajectory import JointLabelSet, JointTolerances, check_joint_label_set

LEAD = 3  # frames a leader arm's command runs ahead of the follower


@pytest.fixture(scope="module")
def leader_reference(joint_reference: Reference) -> Reference:
    """The reference with commands that lead the measured joints by LEAD frames."""
    q = joint_reference.joints
    assert q is not None
    ahead = q[np.minimum(np.arange(len(q)) + LEAD, len(q) - 1)]
    acts = np.hstack([ahead, joint_reference.actions[:, -1:]])
    return dataclasses.replace(joint_reference, actions=acts)


def _retarget(panda: RobotModel, ref: Reference) -> tuple[ApproachState, object]:
    quat = (Rotation.from_rotvec([0.0, 0.2, 0.3]) * Rotation.from_quat(ref.quats[0])).as_quat()
    pos = ref.positions[0] + np.array([0.05, -0.08, 0.04])
    ik = solve_ik(panda, pos, quat, ref.joints[0])
    assert ik.converged
    state = ApproachState(pos, quat, -1.0, joints=ik.q)
    lim = JointLimitsVA(panda.limits.velocity, panda.limits.acceleration)
    return state, retarget_joint(ref, state, panda, config=RetargetConfig(joint_limits=lim))


def _tolerances(panda: RobotModel, fps: float) -> JointTolerances:
    lim = panda.limits
    return JointTolerances(lim.lower, lim.upper, lim.velocity, lim.acceleration, fps)


def test_approach_ends_on_the_recorded_command_and_passes_the_checks(
    panda: RobotModel, leader_reference: Reference
) -> None:
    ref = leader_reference
    state, res = _retarget(panda, ref)
    assert res.status is RetargetStatus.OK, res.reason
    k, n_app = res.junction.index, res.approach_steps
    # the last approach target is the recorded command a_{k*-1}; then a_{k*}, a_{k*+1}, ...
    np.testing.assert_array_equal(res.actions[n_app - 1, :7], ref.actions[k - 1, :7])
    np.testing.assert_array_equal(res.actions[n_app:], ref.actions[k:])
    fk = lambda q: panda.fk(q)[0]  # noqa: E731
    ls = JointLabelSet(
        label="t",
        start_joints=state.joints,
        approach=res.actions[:n_app, :7],
        recorded=ref.actions[k - 2 :, :7],
        start_position=state.position,
        method="rrs",
    )
    tol = _tolerances(panda, ref.fps)
    out = check_joint_label_set(ls, tol, fk)
    assert all(msg == "" for _, msg in out.values()), out
    assert out["ik_residual"][0] < 5e-3  # FK of the joint approach follows the Cartesian one
    # tampered copies fail the check that guards them
    bad = ls.approach.copy()
    bad[-1] += 0.01
    res_c = check_joint_label_set(dataclasses.replace(ls, approach=bad), tol, fk)
    assert "from the recorded command" in res_c["joint_continuity"][1]
    assert "misses the reference's junction" in res_c["reaches"][1]
    bad = ls.approach.copy()
    bad[n_app // 2] += 0.05
    res_r = check_joint_label_set(dataclasses.replace(ls, approach=bad), tol, fk)
    assert "off the Cartesian approach" in res_r["ik_residual"][1]
    assert "x the joint acceleration limit (joint" in res_r["joint_limits"][1]
    bad = ls.approach.copy()
    bad[:, 3] = panda.limits.upper[3] + 0.01
    res_l = check_joint_label_set(dataclasses.replace(ls, approach=bad), tol, fk)
    assert "outside the joint limits" in res_l["joint_limits"][1]


def test_an_approach_the_arm_cannot_follow_is_rejected_with_a_reason(
    panda: RobotModel, joint_reference: Reference
) -> None:
    ref = joint_reference
    state, _ = _retarget(panda, ref)
    far = ApproachState(state.position, state.quat, -1.0,
                        joints=np.asarray(panda.limits.upper) - 1e-3)  # fmt: skip
    lim = JointLimitsVA(panda.limits.velocity, panda.limits.acceleration)
    cfg = RetargetConfig(joint_limits=lim, max_joint_step=0.05)
    res = retarget_joint(ref, far, panda, config=cfg)
    assert res.status is RetargetStatus.IK_FAILED
    assert res.reason.startswith("the arm cannot follow the approach")
