"""A person at the leader: a partial opening, a close in stages with a pause, a hold short of
closed, a release that opens only a little, a full close after it. The events are read
against the range the follower shows, and a staged close is one grasp, where it ends."""

from __future__ import annotations

import numpy as np
import pytest

from annotators.gripper import EventKind, follower_events
from annotators.gripper_range import GripperRange, observed_range
from annotators.registry import SubtaskRule
from annotators.signals import GripperSource
from annotators.subtasks import EpisodeSignals, segment_episode
from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import DatasetError
from rrs.core.joint_names import JointColumns
from rrs.core.robots import PRESETS

SO101 = PRESETS["so101"]  # gripper 100 open .. 0 closed


def _ramp(n: int, a: float, b: float) -> np.ndarray:
    return np.linspace(a, b, n, endpoint=False)


def operator_episode() -> tuple[np.ndarray, np.ndarray, dict[str, int]]:
    """SO-101 follower gripper (0..100) at 30 fps, the arm-at-rest flags, and the truth.

    Open to 35 (not 100) while reaching; close 35 -> 27, a 1 s pause with the arm still,
    close 27 -> 14 onto the cube (the hold); lift and carry (the arm moves); release by
    opening 14 -> 27 (13 of 100: under the 15 % of the nominal range); then a full close.
    """
    parts = [("open", np.full(60, 35.0)), ("stage1", _ramp(8, 35, 27)),
             ("pause", np.full(30, 27.0)), ("stage2", _ramp(10, 27, 14)),
             ("hold", np.full(90, 14.0)), ("release", _ramp(8, 14, 27)),
             ("after", np.full(25, 27.0)), ("close", _ramp(12, 27, 0)), ("end", np.full(20, 0.0))]
    g = np.concatenate([p for _, p in parts])
    starts = np.cumsum([0] + [len(p) for _, p in parts])
    at = {name: int(s) for (name, _), s in zip(parts, starts, strict=False)}
    still = np.ones(len(g), bool)
    still[at["hold"] + 5 : at["release"] - 5] = False  # lift and carry
    still[at["after"] + 2 : at["close"]] = False  # retreat
    return g, still, {"grasp": at["hold"] - 1, "release": at["release"]}


def test_the_observed_range_is_the_followers_open_rest_and_the_robots_closed_end() -> None:
    g, _, _ = operator_episode()
    r = observed_range([g], SO101)
    assert r.source == "observed" and r.open == pytest.approx(35.0) and r.closed == 0.0
    assert r.seen == (0.0, 35.0)
    assert r.to_meta() == {"open": r.open, "closed": 0.0, "source": "observed",
                           "seen": [0.0, 35.0]}  # fmt: skip
    # a follower that opens fully keeps the robot's range (noise does not move thresholds)
    full = np.where(g > 20, 100.0 - 0.5 * (g > 30), g)
    assert observed_range([full], SO101).source == "robot"
    assert observed_range([np.full(50, 40.0)], SO101).source == "robot"  # never moves


def test_a_staged_close_is_one_grasp_at_its_end_and_a_small_release_is_found() -> None:
    g, still, truth = operator_episode()
    nominal = follower_events(SO101.gripper_fraction(g), still=still)
    assert [e.kind for e in nominal] == [EventKind.CLOSE]  # 14 -> 27 is under 15 of 100
    r = observed_range([g], SO101)
    events = follower_events(r.closure(g), still=still)
    assert [(e.kind, e.held) for e in events] == [  # the close after the release holds nothing
        (EventKind.CLOSE, True), (EventKind.OPEN, False), (EventKind.CLOSE, False)]
    assert abs(events[0].frame - truth["grasp"]) <= 1  # the end of stage 2, not stage 1
    assert abs(events[1].frame - truth["release"]) <= 1
    first = follower_events(r.closure(g))  # without the arm's rest: the first stage's end
    assert first[0].frame < truth["grasp"] - 30


def test_a_missing_event_names_the_range_and_the_option() -> None:
    g, still, _ = operator_episode()
    grip = GripperSource(SO101, JointColumns("observation.state", tuple(range(5)), 5), None,
                         ActionSpace(kind="joint_absolute"),
                         GripperRange(100.0, 0.0, "given", (0.0, 35.0)))  # fmt: skip
    events = tuple(follower_events(grip.range.closure(g), still=still))
    sig = EpisodeSignals(2, len(g), events, still, hold_search=10, min_hold=3,
                         gripper_note=grip.note())  # fmt: skip
    rules = (SubtaskRule("grasp", "red_cube"), SubtaskRule("release", "pink_plate"))
    with pytest.raises(DatasetError) as err:
        segment_episode(sig, rules, objects={"red_cube": 1, "pink_plate": 2})
    msg = str(err.value)
    assert ("episode 2: the registry expects a grasp of red_cube but there is no gripper "
            "close that ends with an object held") in msg  # 35 -> 27 -> 14 is small of 100
    assert "ranged 0..35" in msg and "open 100 .. closed 0 (given)" in msg
    assert "--gripper-open/--gripper-closed" in msg
