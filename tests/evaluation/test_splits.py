"""The split files load, are what their names say, and are solvable by the demonstrator."""

from __future__ import annotations

import json

import numpy as np
import pytest

from examples import scene
from examples.demonstrator import Demonstrator, DemoStatus
from examples.evaluation.builder import solves
from examples.evaluation.recipes import UNSEEN_ZONES, clear
from examples.evaluation.splits import SPLIT_NAMES, EpisodeSpec, load_split, split_path
from examples.evaluation.success import Outcome, judge
from examples.tasks import OBJECT_MIN_Y, REGION, SubtaskSpec, Task
from rrs.core.errors import ConfigError, DatasetError

SPLITS = {n: load_split(n) for n in SPLIT_NAMES}


def test_repeats_keep_each_layout_and_draw_fresh_flow_noise():
    split = SPLITS["id"]
    rep = split.repeated(3)
    assert len(rep.episodes) == 3 * len(split.episodes)
    assert len({e.id for e in rep.episodes}) == len(rep.episodes)
    assert len({e.seed for e in rep.episodes}) == len(rep.episodes)
    for i, e in enumerate(split.episodes):
        copies = rep.episodes[3 * i : 3 * i + 3]
        assert copies[0] == e  # the first rollout is the unrepeated one
        assert all((c.layout, c.registry, c.success) == (e.layout, e.registry, e.success)
                   for c in copies)  # fmt: skip
    with pytest.raises(ConfigError, match="repeats=0"):
        split.repeated(0)


def test_every_split_round_trips_and_has_fixed_unique_seeds():
    seeds = [e.seed for s in SPLITS.values() for e in s.episodes]
    assert len(set(seeds)) == len(seeds)
    for name, split in SPLITS.items():
        assert split.name == name and 6 <= len(split.episodes) <= 10
        assert json.loads(split.to_json()) == json.loads(split_path(name).read_text())
        for e in split.episodes:
            assert EpisodeSpec.from_dict(e.to_dict()) == e
            assert clear(e.layout)
            assert e.max_env_steps >= e.demo_frames


@pytest.mark.slow
def test_every_episode_is_solved_by_the_scripted_demonstrator(sim):
    """All 24 episodes, physics only (~0.5 s each): the splits are fair.

    Exact frame counts against the committed split files (made on another machine): the
    physics reaches a count only through the rounding of a path length to whole frames, and
    the ~1e-6 spread between CPUs (docs/determinism.md) is far below a frame's motion."""
    demo = Demonstrator(sim, render_size=None)
    for split in SPLITS.values():
        for e in split.episodes:
            assert solves(demo, e) == e.demo_frames, e.id


def _in_region(x: float, y: float) -> bool:
    return REGION[0][0] <= x <= REGION[0][1] and OBJECT_MIN_Y <= y <= REGION[1][1]


def test_object_split_moves_the_referred_object_where_no_demo_stood():
    kinds = {e.kind for e in SPLITS["object"].episodes}
    assert kinds == {"unseen_position", "swap"}
    for e in SPLITS["object"].episodes:
        x, y, _ = e.layout.objects[e.registry[0].target]
        if e.kind == "unseen_position":
            assert not _in_region(x, y)
            assert any(a <= x <= b and c <= y <= d for (a, b), (c, d) in UNSEEN_ZONES)


def test_layout_split_rearranges_plates_and_adds_distractors():
    for e in SPLITS["layout"].episodes:
        left, right = e.layout.plates["left_plate"], e.layout.plates["right_plate"]
        if e.kind == "plates_swapped":
            assert left[1] < 0 < right[1]  # training: left at +y, right at -y
        if e.kind == "plate_outside":
            plate = next(s.target for s in e.registry if s.action_type == "release")
            assert e.layout.plates[plate][0] > REGION[0][1]
        used = {s.obj for s in e.registry if s.obj}
        targets = [s.target for s in e.registry if s.target in e.layout.plates]
        targets += [s.target for s in e.registry if s.action_type == "grasp"]
        for name in (o.name for o in scene.OBJECTS if o.name not in used):
            xy = np.array(e.layout.objects[name][:2])
            pos = {**{k: v[:2] for k, v in e.layout.objects.items()}, **e.layout.plates}
            near = min(np.hypot(*(xy - np.array(pos[t]))) for t in targets)
            assert near < scene.PLATE_RADIUS + 0.01 + 0.045 + 0.04, (e.id, name)


def test_decomposition_fails_when_the_whole_learned_task_is_done(sim):
    """The parent task's earlier subtasks done too: the goal holds, the episode fails."""
    demo = Demonstrator(sim, render_size=None)
    decomposed = [e for e in SPLITS["task"].episodes if e.kind == "decomposition"]
    assert {e.family for e in decomposed} == {"place_two", "drawer_store"}
    for e in decomposed:
        forbidden = [c for c in e.success if not c.holds]
        assert forbidden
        f = forbidden[0]  # perform the forbidden effect first, then the episode's registry
        prefix = (SubtaskSpec("grasp", f.obj, f.obj), SubtaskSpec("release", f.target, f.obj))
        ep = demo.run(Task(e.family, "whole", prefix + e.registry), e.layout)
        assert ep.status is DemoStatus.SUCCESS
        assert judge(sim, e.success) is Outcome.WHOLE_TASK


def test_composition_chains_subtasks_of_different_families():
    comp = [e for e in SPLITS["task"].episodes if e.kind == "composition"]
    assert comp
    for e in comp:
        kinds = [(s.action_type, s.target == "drawer") for s in e.registry]
        has_plate = ("release", False) in kinds
        assert has_plate and (("close", True) in kinds or ("release", True) in kinds)


def test_bad_split_names_and_files_are_rejected(tmp_path):
    with pytest.raises(ConfigError, match="'id', 'object', 'layout', 'task'"):
        load_split("nope")
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema_version": 1, "name": "x", "episodes": [{"id": "a"}]}))
    with pytest.raises(DatasetError, match="malformed episode"):
        load_split(str(bad))
