"""The gripper channel while holding (Eq. 10 note): never a release before the interaction."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from dataset_tools.rain_meta import ActionSpace
from rrs.core.gripper_hold import hold_gripper
from rrs.core.retarget import retarget_ee
from rrs.core.retarget_types import ApproachState, Reference, RetargetConfig
from rrs.core.timing import CartesianLimits
from validators.gripper import GripperRange, gripper_failure, held_actions

SPACE = ActionSpace()
CFG = RetargetConfig(limits=CartesianLimits(speed=0.5, acceleration=2.0))
OPEN, CLOSED = SPACE.gripper_open, SPACE.gripper_closed


def _holding_state(ref: Reference) -> ApproachState:
    quat = (Rotation.from_rotvec([0.0, 0.2, 0.3]) * Rotation.from_quat(ref.quats[0])).as_quat()
    pos = ref.positions[0] + np.array([0.05, -0.08, 0.04])
    return ApproachState(pos, quat, gripper=CLOSED, holding=True)


def _close_reference(ee_reference: Reference) -> Reference:
    """A ``close`` reference recorded with an empty hand: the gripper open throughout."""
    acts = ee_reference.actions.copy()
    acts[:, 6] = OPEN
    return dataclasses.replace(ee_reference, actions=acts, action_type="close")


def test_close_while_holding_keeps_the_hand_closed(ee_reference: Reference) -> None:
    ref = _close_reference(ee_reference)
    res = retarget_ee(ref, _holding_state(ref), space=SPACE, config=CFG)
    assert res.ok, res.reason
    k, n_app = res.junction.index, res.approach_steps
    np.testing.assert_array_equal(res.actions[:, 6], CLOSED)  # the object is never dropped
    np.testing.assert_array_equal(res.actions[n_app:, :6], ref.actions[k:, :6])  # arm unchanged
    # with an empty hand the recorded gripper values are reused unchanged
    empty = dataclasses.replace(_holding_state(ref), gripper=OPEN, holding=False)
    res = retarget_ee(ref, empty, space=SPACE, config=CFG)
    np.testing.assert_array_equal(res.actions[res.approach_steps :], ref.actions[k:])


def test_release_lets_go_at_its_interaction_not_before(ee_reference: Reference) -> None:
    i_int = ee_reference.interaction_index
    acts = ee_reference.actions.copy()
    acts[:, 6] = CLOSED
    acts[i_int - 3 :, 6] = OPEN  # a leader arm commands the release 3 frames early
    ref = dataclasses.replace(ee_reference, actions=acts, action_type="release")
    res = retarget_ee(ref, _holding_state(ref), space=SPACE, config=CFG)
    assert res.ok, res.reason
    k, n_app = res.junction.index, res.approach_steps
    step = n_app + i_int - k
    np.testing.assert_array_equal(res.actions[:step, 6], CLOSED)
    np.testing.assert_array_equal(res.actions[step:, 6], OPEN)
    # the checker's own reading of the contract gives the same commands
    again = held_actions(
        res.actions[:n_app], ref.actions[k:], holding=True, closed=CLOSED, release=True,
        interaction_step=step,
    )  # fmt: skip
    np.testing.assert_array_equal(again, res.actions)
    grip = GripperRange(OPEN, CLOSED)
    assert gripper_failure(res.actions[:16], approach_steps=n_app, holding=True, release=True,
                           interaction_step=step, grip=grip) == ""  # fmt: skip
    # the unreconciled chunk (recorded release 3 frames early) is caught when it shows
    raw = np.vstack([res.actions[:n_app], ref.actions[k:]])
    msg = gripper_failure(raw, approach_steps=n_app, holding=True, release=True,
                          interaction_step=step, grip=grip)  # fmt: skip
    assert f"chunk step {step - 3} commands a release" in msg


@pytest.mark.parametrize(("open_", "closed"), [(-1.0, 1.0), (0.04, 0.0), (100.0, 0.0)])
def test_checker_works_in_any_gripper_units(open_: float, closed: float) -> None:
    grip = GripperRange(open_, closed)
    chunk = np.zeros((16, 7))
    chunk[:, 6] = closed
    ok = gripper_failure(chunk, approach_steps=5, holding=True, release=False,
                         interaction_step=40, grip=grip)  # fmt: skip
    assert ok == ""
    chunk[12, 6] = 0.8 * open_ + 0.2 * closed
    msg = gripper_failure(chunk, approach_steps=5, holding=True, release=False,
                          interaction_step=40, grip=grip)  # fmt: skip
    assert "chunk step 12 commands a release" in msg
    # an empty hand must approach open
    chunk[:, 6] = closed
    msg = gripper_failure(chunk, approach_steps=5, holding=False, release=False,
                          interaction_step=40, grip=grip)  # fmt: skip
    assert "approach step 0" in msg and "empty hand" in msg


def test_hold_gripper_counts_and_copies() -> None:
    a = np.zeros((10, 4))
    a[:, 3] = OPEN
    out = hold_gripper(a, holding=True, held_command=CLOSED, action_type="release",
                       interaction_step=6)  # fmt: skip
    assert out.changed == 6 and out.until == 6
    assert np.all(a[:, 3] == OPEN)  # the input is not modified
    out = hold_gripper(a, holding=True, held_command=CLOSED, action_type="close",
                       interaction_step=6)  # fmt: skip
    assert out.changed == 10
