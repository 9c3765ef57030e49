"""The harness check: ground-truth chunks and completion labels through the real runner."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from dataset_tools.rain_meta import read_rain_meta
from examples.controller import EEDeltaController
from examples.evaluation.oracle import oracle_rollout
from examples.sim import TabletopSim
from rain_model.runner import RunStatus, SubtaskSpec


class ReplayEnv:
    """The scene behind the runner's interface; the oracle needs no images."""

    def __init__(self, sim: TabletopSim | None) -> None:
        self.sim, self.env_steps = sim, 0
        self.controller = EEDeltaController(sim) if sim is not None else None

    def observe(self):
        return {}

    def target_masks(self, subtask):
        return {}

    def step(self, action) -> None:
        if self.controller is not None:
            self.controller.step(np.asarray(action, float))
        self.env_steps += 1


def _episodes(root: Path):
    table = pq.read_table(next((root / "data").rglob("*.parquet"))).to_pandas()
    return table.groupby("episode_index")


@pytest.mark.slow
def test_ground_truth_completion_switches_on_every_subtask_of_the_training_episodes(
    labelled: Path,
) -> None:
    meta = read_rain_meta(labelled)
    window = float(meta.label_params["completion_window"])
    with TabletopSim() as sim:
        for ep, d in _episodes(labelled):
            subtasks = meta.episode_subtasks(int(ep))
            registry = [SubtaskSpec(s.action_type, s.target) for s in subtasks]
            ends = [s.end for s in subtasks]
            actions = np.stack(d["action"].values)
            np.testing.assert_array_equal(  # the oracle's labels are the annotators'
                np.stack(d["label.completion"].values).ravel(),
                np.concatenate([(s.end - np.arange(s.start, s.end + 1)) / sim.fps <= window + 1e-9
                                for s in subtasks]),
            )  # fmt: skip
            sim.set_state(np.asarray(d.iloc[0]["label.sim_state"]))
            env = ReplayEnv(sim)
            result = oracle_rollout(env, registry, actions, ends, fps=sim.fps, window=window,
                                    max_env_steps=len(actions) + 40)  # fmt: skip
            assert result.status is RunStatus.COMPLETED, (ep, result.switches)
            # switch at the second step inside the window, each subtask once, in order
            expected = [math.ceil(e - window * sim.fps - 1e-9) + 1 for e in ends]
            assert [s.env_step for s in result.switches] == expected
            assert [s.subtask for s in result.switches] == list(range(len(subtasks)))
            for s in subtasks:
                if s.action_type != "grasp":
                    assert sim.subtask_done(s.action_type, s.target, s.held_object), (ep, s)


@pytest.mark.slow
def test_a_demo_dataset_is_a_split_of_its_own_episodes(labelled: Path) -> None:
    from examples.evaluation.splits import load_split

    meta = read_rain_meta(labelled)
    split = load_split(str(labelled))
    assert len(split.episodes) == len(meta.extra["episodes"])
    for i, ep in enumerate(split.episodes):
        subtasks = meta.episode_subtasks(i)
        assert [(r.action_type, r.target) for r in ep.registry] == [
            (s.action_type, s.target) for s in subtasks
        ]
        assert [c.action_type for c in ep.success] == [
            s.action_type for s in subtasks if s.action_type != "grasp"
        ]
        assert ep.demo_frames == subtasks[-1].end + 1 and ep.max_env_steps >= ep.demo_frames
