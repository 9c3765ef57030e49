"""Gripper events from the follower's state, thresholds relative to the gripper's range,
action spaces detected from names, EE poses from named joints in degrees."""

from __future__ import annotations

import numpy as np
import pytest

from annotators.action_space import detect_action_space
from annotators.ee_pose import EEPoser, EESource, dataset_robot
from annotators.gripper import EventKind, GripperConfig, command_events, follower_events
from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import ConfigError, DatasetError
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS

SO101 = PRESETS["so101"]
NAMES = [*SO101.joint_features, "gripper.pos"]
LAG = 3  # the follower trails the leader by this many frames


def _ramp(t: np.ndarray, t0: int, t1: int, a: float, b: float) -> np.ndarray:
    return a + (b - a) * np.clip((t - t0) / (t1 - t0), 0.0, 1.0)


def _recording() -> tuple[np.ndarray, np.ndarray, int, int]:
    """Leader and follower gripper (0..100, SO-101 units) of one pick and place.

    The leader closes fully over frames 40..46 and opens over 70..76; the follower repeats it
    LAG frames later but its jaws stop on a 22-unit-wide object. A 0.07 step at frame 15
    (encoder jitter while the arm moves) must not count. Returns (leader, follower, frame
    where the follower stops closing, frame where it starts opening).
    """
    t = np.arange(100)
    leader = np.where(t < 70, _ramp(t, 40, 46, 40.0, 0.0), _ramp(t, 70, 76, 0.0, 40.0))
    follower = np.maximum(np.r_[np.full(LAG, leader[0]), leader[:-LAG]], 22.0)
    follower[15:] += 0.07
    stop = int(np.flatnonzero(follower <= 22.07 + 1e-9)[0])
    start = int(np.flatnonzero(np.diff(follower) > 0.5)[0] + 1)
    return leader, follower, stop, start


def test_grasp_where_the_follower_stops_closing_release_where_it_starts_opening() -> None:
    leader, follower, stop, start = _recording()
    events = follower_events(SO101.gripper_fraction(follower))
    assert [(e.kind, e.frame, e.held) for e in events] == [
        (EventKind.CLOSE, stop, True),
        (EventKind.OPEN, start, False),
    ]
    assert stop == 40 + LAG + 3 and start == 70 + LAG + 4  # not the leader's 40 / 70
    # the leader's command crosses its midpoint frames earlier than the jaws touch
    lead = command_events(np.c_[np.zeros((100, 5)), leader], open_value=40.0, closed_value=0.0)
    assert [e.frame for e in lead] == [44, 73] and lead[0].frame < stop


def test_jitter_and_slow_drift_are_not_events_but_an_empty_close_is_not_held() -> None:
    t = np.arange(60)
    jitter = 40.0 + 0.07 * (t % 2) + 0.05 * t / 60  # 0.07 steps and a 0.05 drift
    assert follower_events(SO101.gripper_fraction(jitter)) == []
    empty = _ramp(t, 20, 26, 40.0, 0.5)  # closes to 0.5 of 0..100: nothing between the jaws
    (close,) = follower_events(SO101.gripper_fraction(empty))
    assert close.kind is EventKind.CLOSE and close.frame == 26 and close.held is False
    # the same thresholds in metres: a Panda closing from 80 mm onto a 40 mm block
    width = _ramp(t, 20, 26, 0.08, 0.04)
    (grasp,) = follower_events(PRESETS["panda"].gripper_fraction(width))
    assert grasp.frame == 26 and grasp.held is True
    with pytest.raises(ConfigError, match="fractions"):
        GripperConfig(event_fraction=4.0)


def test_ee_pose_from_named_degrees_matches_fk_in_radians() -> None:
    rng = np.random.default_rng(0)
    deg = rng.uniform(-60.0, 60.0, size=(5, 5))
    order = [4, 2, 0, 5, 1, 3]  # columns shuffled: matched by name, not position
    names = [NAMES[i] for i in order]
    state = np.c_[deg, np.full(5, 30.0)][:, order]
    poses = EEPoser(EESource(), SO101, names)(state)
    model = RobotModel.from_spec(SO101)
    for t in range(5):
        pos, _ = model.fk(np.deg2rad(deg[t]))
        np.testing.assert_allclose(poses[t, :3], pos, atol=1e-12)
    with pytest.raises(DatasetError, match=r"shoulder_pan\.pos.*joint_0"):
        EEPoser(EESource(), SO101, [f"joint_{i}" for i in range(6)])
    with pytest.raises(ConfigError, match="pass --robot"):
        EEPoser(EESource(), None, names)


def test_action_space_detected_from_names_or_given_never_assumed() -> None:
    space = detect_action_space(given=None, recorded=None, names=NAMES, dim=6, robot=SO101)
    assert space.kind == "joint_absolute"
    assert (space.gripper_open, space.gripper_closed) == (100.0, 0.0)
    delta = ["dx", "dy", "dz", "drx", "dry", "drz", "gripper"]
    ee = detect_action_space(given=None, recorded=None, names=delta, dim=7, robot=SO101)
    assert ee == ActionSpace()
    with pytest.raises(DatasetError, match="--action-space"):
        detect_action_space(given=None, recorded=None, names=None, dim=7, robot=PRESETS["panda"])
    with pytest.raises(DatasetError, match="wrist_roll"):
        detect_action_space(given="joint_absolute", recorded=None, names=delta, dim=7,
                            robot=SO101)  # fmt: skip
    recorded = ActionSpace(kind="joint_absolute", gripper_open=0.08, gripper_closed=0.0)
    assert detect_action_space(given=None, recorded=recorded, names=None, dim=8,
                               robot=None) == recorded  # fmt: skip


def test_dataset_robot_from_lerobot_robot_type() -> None:
    assert dataset_robot(None, {}, "so101_follower") == SO101
    assert dataset_robot(None, {}, "koch_follower") is None
    assert dataset_robot(None, SO101.to_dict(), None) == SO101
