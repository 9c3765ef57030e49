"""Gripper-event subtask segmentation against the demo generator's subtask table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from annotator_cases import Annotated

from annotators.gripper import EventKind, follower_events
from annotators.motion import MotionConfig, still_frames
from annotators.registry import load_registry, registry_from_dict
from annotators.subtasks import EpisodeSignals, rules_from_events, segment_episode
from dataset_tools.rain_meta import read_rain_meta
from rrs.core.errors import DatasetError
from rrs.core.robots import PRESETS


def test_boundaries_targets_and_types_match_ground_truth(annotated: Annotated) -> None:
    truth = read_rain_meta(annotated.src).subtasks
    found = read_rain_meta(annotated.out).subtasks
    assert len(found) == len(truth) == 9
    for f, t in zip(found, truth, strict=True):
        assert (f.episode, f.index, f.action_type) == (t.episode, t.index, t.action_type)
        assert abs(f.start - t.start) <= 2 and abs(f.end - t.end) <= 2
        assert abs(f.interaction_frame - t.interaction_frame) <= 2
        assert (f.target, f.target_id, f.held_object) == (t.target, t.target_id, t.held_object)
    b = annotated.summary.boundary
    assert b is not None and b.subtasks == 9 and b.max_end_error <= 2
    assert b.label_agreement == 1.0


def test_hand_state_changes_at_grasp_and_release_frames(
    annotated: Annotated, labels: dict[str, np.ndarray]
) -> None:
    hand, ep = labels["label.hand_state"], labels["episode_index"]
    for e in range(3):
        h = hand[ep == e]
        changes = np.flatnonzero(np.diff(h)) + 1
        rows = read_rain_meta(annotated.out).episode_subtasks(e)
        expected = [s.interaction_frame for s in rows if s.action_type in ("grasp", "release")]
        assert changes.tolist() == expected
        assert h[0] == 0 and set(np.unique(h)) <= {0, 1}


def _signals(demo: Path, episode: int) -> tuple[EpisodeSignals, str]:
    from annotators.source import SourceDataset

    src = SourceDataset(demo)
    span = src.episodes[episode]
    state, actions = src.episode(span, "observation.state"), src.episode(span, "action")
    closure = PRESETS["panda"].gripper_fraction(state[:, -1])
    events = tuple(follower_events(closure))
    still = still_frames(actions, kind="ee_delta", arm_dims=6)
    return EpisodeSignals(episode, span.length, events, still, 10, 3), span.task


def test_without_registry_events_alone_give_grasp_release_pairs(demo_dataset: Path) -> None:
    truth = read_rain_meta(demo_dataset)
    sig, _ = _signals(demo_dataset, 1)
    seg = segment_episode(sig, rules_from_events(sig.events), objects={})
    gt = truth.episode_subtasks(1)
    assert [s.action_type for s in seg.subtasks] == [s.action_type for s in gt]
    assert [s.end for s in seg.subtasks] == [s.end for s in gt]
    assert all(s.target == "" and s.target_id == 0 for s in seg.subtasks)


def test_close_without_object_is_not_a_grasp(demo_dataset: Path) -> None:
    sig, _ = _signals(demo_dataset, 2)  # drawer task: the hand closes empty to push the drawer
    closes = [e for e in sig.events if e.kind is EventKind.CLOSE]
    assert [e.held for e in closes] == [True, False]
    assert [r.action_type for r in rules_from_events(sig.events)] == ["grasp", "release"]


def test_motion_stop_rule_finds_the_end_of_the_drawer_push(demo_dataset: Path) -> None:
    truth = read_rain_meta(demo_dataset).episode_subtasks(2)
    sig, task = _signals(demo_dataset, 2)
    reg = registry_from_dict(
        {"tasks": [{"task": "put the {obj} in the drawer and close it", "subtasks": [
            {"action_type": "grasp", "target": "{obj}"},
            {"action_type": "release", "target": "drawer"},
            {"action_type": "close", "target": "drawer", "interaction": "motion_stop"}]}]},
        source="test",
    )  # fmt: skip
    objects = {"blue_block": 3, "drawer": 6}
    seg = segment_episode(sig, reg.resolve(task, episode=2), objects=objects)
    close, gt = seg.subtasks[2], truth[2]
    assert (close.start, close.end) == (gt.start, gt.end)
    # the arm stops after the drawer reaches its closed position
    assert gt.interaction_frame < close.interaction_frame <= gt.end


def test_registry_expecting_a_missing_grasp_is_an_error(demo_dataset: Path) -> None:
    sig, task = _signals(demo_dataset, 0)
    rules = load_registry("tabletop").resolve(task, episode=0)
    with pytest.raises(DatasetError, match="episode 0: the registry expects a grasp"):
        segment_episode(sig, rules[:1] * 2, objects={"blue_block": 3, "right_plate": 5})


def test_still_frames_and_motion_config() -> None:
    actions = np.zeros((6, 7))
    actions[2, 0] = 0.5
    assert still_frames(actions, kind="ee_delta", arm_dims=6).tolist() == [1, 1, 0, 1, 1, 1]
    joints = np.cumsum(np.r_[[0, 0, 0.1, 0, 0, 0]])[:, None] * np.ones((1, 7))
    out = still_frames(joints, kind="joint_absolute", arm_dims=6, config=MotionConfig())
    assert out.tolist() == [1, 1, 0, 1, 1, 1]
