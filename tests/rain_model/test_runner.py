"""The subtask runner: 8 actions per chunk, switch at completion >= 0.7 twice in a row."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from dataset_tools.rain_meta import read_rain_meta
from rain_model import get_preset
from rain_model.configuration_rain import DeployConfig
from rain_model.modeling_rain import RainModel
from rain_model.policy import PolicyOutput, RainPolicy
from rain_model.runner import RunStatus, SubtaskRunner, SubtaskSpec, registry_from_meta
from rrs.core.errors import ConfigError

REGISTRY = [SubtaskSpec("grasp", "cube"), SubtaskSpec("release", "plate")]
AT_QUERIES = DeployConfig(progress_every=8)  # completion judged at chunk queries only


class ScriptedPolicy:
    """Returns chunks whose rows encode (call, row) and a scripted completion sequence."""

    def __init__(self, completions):
        self.completions, self.calls = list(completions), []

    def predict(self, observation, action_type, masks=None):
        call = len(self.calls)
        self.calls.append((action_type, dict(masks)))
        chunk = np.array([[call, row] for row in range(16)], dtype=np.float32)
        return PolicyOutput(
            chunk=chunk,
            plan=np.zeros((8, 3)),
            completion=self.completions[call],
            distance=0.0,
            alignment=0.0,
        )


class RecordingEnv:
    """Fixed observation; masks name the subtask's target; records every action."""

    def __init__(self):
        self.actions = []

    def observe(self):
        return {
            "agentview": np.zeros((32, 32, 3), np.uint8),
            "wrist": np.zeros((32, 32, 3), np.uint8),
            "observation.state": np.zeros(8, np.float32),
        }

    def target_masks(self, subtask):
        return {"agentview": np.full((32, 32), subtask.target == "cube")}

    def step(self, action):
        self.actions.append(np.asarray(action))


def test_switches_after_two_consecutive_confident_steps():
    policy = ScriptedPolicy([0.1, 0.8, 0.5, 0.75, 0.9, 0.95, 0.2, 0.7, 0.71])
    env = RecordingEnv()
    result = SubtaskRunner(policy, REGISTRY, deploy=AT_QUERIES).run(env, max_env_steps=1000)
    assert result.status is RunStatus.COMPLETED and result.subtasks_completed == 2
    # calls 0-3 and 5-7 execute a chunk; calls 4 and 8 switch instead
    assert result.env_steps == 7 * 8 == len(env.actions)
    assert [(s.subtask, s.policy_step, s.env_step) for s in result.switches] == [
        (0, 4, 32),
        (1, 8, 56),
    ]
    assert [c[0] for c in policy.calls] == ["grasp"] * 5 + ["release"] * 4
    assert policy.calls[0][1]["agentview"].all() and not policy.calls[5][1]["agentview"].any()
    executed = np.stack(env.actions)
    assert set(executed[:, 1].astype(int)) == set(range(8))  # only the first 8 rows of a chunk
    assert list(executed[::8, 0].astype(int)) == [0, 1, 2, 3, 5, 6, 7]


def test_runs_out_of_steps_mid_chunk():
    result = SubtaskRunner(ScriptedPolicy([0.0] * 10), REGISTRY, deploy=AT_QUERIES).run(
        RecordingEnv(), max_env_steps=20
    )
    assert result.status is RunStatus.OUT_OF_STEPS
    assert (result.env_steps, result.subtasks_completed, len(result.completions)) == (20, 0, 3)


class StepIndexedPolicy:
    """Completion of a subtask as a function of the executed step count: 1 inside its window."""

    def __init__(self, env, windows):
        self.env, self.windows, self.judged = env, windows, []

    def _completion(self, action_type):
        t = len(self.env.actions)
        self.judged.append(t)
        lo, hi = self.windows[action_type]
        return float(lo <= t <= hi)

    def predict(self, observation, action_type, masks=None):
        chunk = np.zeros((16, 2), np.float32)
        return PolicyOutput(chunk, np.zeros((8, 3)), self._completion(action_type), 0.0, 0.0)

    def progress(self, observation, action_type, masks=None):
        return self._completion(action_type)


def test_every_step_judging_switches_inside_a_window_shorter_than_two_queries():
    # windows of 5 steps (0.25 s at 20 Hz) that two queries 8 steps apart cannot both see
    env = RecordingEnv()
    windows = {"grasp": (19, 23), "release": (45, 49)}
    policy = StepIndexedPolicy(env, windows)
    result = SubtaskRunner(policy, REGISTRY).run(env, max_env_steps=200)
    assert result.status is RunStatus.COMPLETED
    assert [(s.subtask, s.env_step) for s in result.switches] == [(0, 20), (1, 46)]
    assert policy.judged == list(range(21)) + list(range(20, 47))  # each state judged once
    env2 = RecordingEnv()
    slow = SubtaskRunner(StepIndexedPolicy(env2, windows), REGISTRY,
                         deploy=AT_QUERIES).run(env2, max_env_steps=200)  # fmt: skip
    assert slow.status is RunStatus.OUT_OF_STEPS and slow.subtasks_completed == 0


def test_runner_drives_a_real_policy(rain_dataset):
    cfg = get_preset("rain-tiny").replace(
        model={
            "views": ("agentview", "wrist"),
            "action_types": ("grasp", "release"),
            "state_dim": 8,
            "action_dim": 7,
        }
    )
    env = RecordingEnv()
    policy = RainPolicy(RainModel(cfg.model), cfg)
    result = SubtaskRunner(policy, REGISTRY).run(env, max_env_steps=12)
    assert result.env_steps == 12 and all(a.shape == (7,) for a in env.actions)
    # every completion the runner records is the Progress Head's for what it was shown: the
    # fixed observation with the current subtask's action type and target masks
    own = {
        s.action_type: policy.predict(env.observe(), s.action_type, env.target_masks(s)).completion
        for s in REGISTRY
    }
    assert result.completions and result.completions[0] == pytest.approx(own["grasp"], abs=1e-6)
    assert all(min(abs(c - v) for v in own.values()) < 1e-6 for c in result.completions)


def test_registry_from_dataset_metadata(rain_dataset):
    reg = registry_from_meta(read_rain_meta(rain_dataset), 1)
    assert reg == REGISTRY
    with pytest.raises(ConfigError, match="registry is empty"):
        SubtaskRunner(ScriptedPolicy([]), [])


class PointingEnv(RecordingEnv):
    """:class:`RecordingEnv` that also knows each subtask's interaction point."""

    POINTS = {"cube": (0.5, 0.1, 0.02), "plate": (0.4, -0.2, 0.05)}

    def __init__(self):
        super().__init__()
        self.asked = []

    def target_point(self, subtask):
        self.asked.append(subtask.target)
        return np.array(self.POINTS[subtask.target])


def test_a_privileged_policy_reads_the_true_target_from_the_environment():
    """The ladder's upper bound: with model.privileged_target the interaction point is an
    input. The runner asks the environment for it at every evaluation; the output depends on
    it; a policy without it is refused."""
    from rain_model.configuration_rain import PRIVILEGED_TARGET

    cfg = get_preset("rain-tiny").replace(model={
        "views": ("agentview", "wrist"), "action_types": ("grasp", "release"),
        "state_dim": 8, "action_dim": 7, "privileged_target": True})  # fmt: skip
    model, g = RainModel(cfg.model), torch.Generator().manual_seed(0)
    with torch.no_grad():  # generic weights: zero-initialised adaLN gates hide the context
        for p in model.parameters():
            p.copy_(torch.randn(p.shape, generator=g) * 0.3)
    policy = RainPolicy(model, cfg)
    assert policy.needs_target_point
    env = PointingEnv()
    obs = env.observe()
    with pytest.raises(ConfigError, match=PRIVILEGED_TARGET):
        policy.predict(obs, "grasp", env.target_masks(REGISTRY[0]))
    a = policy.predict({**obs, PRIVILEGED_TARGET: PointingEnv.POINTS["cube"]}, "grasp", seed=0)
    b = policy.predict({**obs, PRIVILEGED_TARGET: PointingEnv.POINTS["plate"]}, "grasp", seed=0)
    assert np.abs(a.plan - b.plan).max() > 1e-4
    result = SubtaskRunner(policy, REGISTRY).run(env, max_env_steps=4)
    # one point per evaluation (queries and Progress Head checks), for the current subtask
    assert len(env.asked) >= result.env_steps > 0 and env.asked[0] == "cube"
    assert env.asked[-1] == REGISTRY[min(result.subtasks_completed, 1)].target
