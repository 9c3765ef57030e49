"""The completion filter the switching rule reads, and switch precision and recall."""

from __future__ import annotations

import dataclasses

import pytest
from test_runner import AT_QUERIES, REGISTRY, RecordingEnv, ScriptedPolicy

from examples.evaluation.switching import SubtaskReadings, first_switch, switch_scores
from rain_model.completion_filter import filtered
from rain_model.configuration_rain import DeployConfig
from rain_model.runner import SubtaskRunner
from rrs.core.errors import ConfigError

#: The flicker seen in rollouts: every other reading under 0.7, so never two in a row.
FLICKER = [0.78, 0.65, 0.95, 0.66, 0.9, 0.62]


def test_the_median_of_three_steadies_a_flickering_head():
    assert first_switch(FLICKER) is None  # the paper's rule on the raw readings
    med = filtered(FLICKER, "median3")
    assert med[:3] == pytest.approx([0.78, 0.715, 0.78])  # causal: 1, 2, then 3 readings
    assert first_switch(med) == 1
    assert filtered(FLICKER, "mean3")[2] == pytest.approx((0.78 + 0.65 + 0.95) / 3)
    assert filtered([0.1, 0.95, 0.1, 0.1], "median3") == pytest.approx([0.1, 0.525, 0.1, 0.1])
    with pytest.raises(ConfigError, match="median3"):
        DeployConfig(completion_filter="median5")


def test_the_runner_switches_on_the_filtered_readings():
    def run(kind: str) -> int:
        deploy = dataclasses.replace(AT_QUERIES, completion_filter=kind)
        policy = ScriptedPolicy(FLICKER + [0.1] * 20)
        return SubtaskRunner(policy, REGISTRY, deploy=deploy).run(
            RecordingEnv(), max_env_steps=8 * 20).subtasks_completed  # fmt: skip

    assert run("none") == 0 and run("median3") >= 1


def test_precision_and_recall_count_early_correct_and_missed_switches():
    window_start = 6  # readings 6.. are labelled complete
    subtasks = [
        SubtaskReadings("e0", "grasp", (0.1,) * 6 + (0.8, 0.9), window_start),  # correct
        SubtaskReadings("e0", "release", (0.8, 0.9) + (0.1,) * 6, window_start),  # early
        SubtaskReadings("e1", "grasp", (0.1,) * 8, window_start),  # missed
        SubtaskReadings("e1", "release", (*FLICKER, 0.8, 0.9), window_start),  # raw: correct
    ]
    raw = switch_scores(subtasks)
    assert (raw["correct"], raw["early"], raw["missed"]) == (2, 1, 1)
    assert raw["precision"] == pytest.approx(2 / 3) and raw["recall"] == pytest.approx(2 / 4)
    # the median fires on the flicker (early there) and needs 3 readings to pass two high
    # ones: the first subtask's 2 in-window readings are not enough (the labels give 10)
    med = switch_scores(subtasks, completion_filter="median3")
    assert (med["correct"], med["early"], med["missed"]) == (0, 2, 2)
