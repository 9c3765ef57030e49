"""The live runner: one action per tick, the same actions and switches as ``run``; overrides."""

from __future__ import annotations

import numpy as np

from rain_model.configuration_rain import DeployConfig
from rain_model.live_runner import LiveRunner
from rain_model.policy import PolicyOutput
from rain_model.runner import SubtaskRunner, SubtaskSpec

REGISTRY = [SubtaskSpec("grasp", "cube"), SubtaskSpec("release", "plate")]


class ScriptedPolicy:
    """Chunks whose rows encode (call, row); completions from a script (queries and
    Progress-Head readings alike), 0 once it runs out."""

    def __init__(self, completions):
        self.completions, self.calls, self.masks = list(completions), 0, []

    def _next(self) -> float:
        return self.completions.pop(0) if self.completions else 0.0

    def predict(self, observation, action_type, masks=None):
        call, self.calls = self.calls, self.calls + 1
        self.masks.append((action_type, dict(masks)))
        chunk = np.array([[call, row] for row in range(16)], dtype=np.float32)
        return PolicyOutput(chunk, np.zeros((8, 3)), self._next(), 0.0, 0.0)

    def progress(self, observation, action_type, masks=None):
        self.masks.append((action_type, dict(masks)))
        return self._next()


class RecordingEnv:
    def __init__(self):
        self.actions = []

    def observe(self):
        return {"agentview": np.zeros((8, 8, 3), np.uint8), "observation.state": np.zeros(8)}

    def target_masks(self, subtask):
        return {"agentview": np.full((8, 8), subtask.target == "cube")}

    def step(self, action):
        self.actions.append(np.asarray(action))


SCRIPT = [0.1, 0.2, 0.3, 0.8, 0.9, 0.1] + [0.0] * 20 + [0.75, 0.8] + [0.0] * 5 + [0.9, 0.95]


def test_ticks_execute_what_run_executes():
    deploy = DeployConfig(progress_every=1)
    env_a, env_b = RecordingEnv(), RecordingEnv()
    ran = SubtaskRunner(ScriptedPolicy(SCRIPT), REGISTRY, deploy=deploy).run(env_a,
                                                                              max_env_steps=500)
    live = LiveRunner(ScriptedPolicy(SCRIPT), REGISTRY, deploy=deploy)
    ticks = []
    while not live.done and live.env_steps < 500:
        ticks.append(live.tick(env_b))
    assert len(env_a.actions) == len(env_b.actions) == ran.env_steps > 0
    np.testing.assert_array_equal(np.stack(env_a.actions), np.stack(env_b.actions))
    assert live.completions == ran.completions
    assert sum(t.switched for t in ticks) == ran.subtasks_completed == 2


def test_overrides_move_the_subtask_and_drop_the_chunk():
    live, env = LiveRunner(ScriptedPolicy([]), REGISTRY), RecordingEnv()
    live.tick(env)  # query 0, action 0
    assert live.current_subtask == 0 and len(live._pending) == 7
    live.next_subtask()
    t = live.tick(env)
    assert t.queried and t.subtask == 1 and env.actions[-1][0] == 1  # a fresh chunk
    live.next_subtask()
    assert live.done and live.tick(env).subtask == 2 and len(env.actions) == 2
    live.previous_subtask()
    live.previous_subtask()
    live.previous_subtask()  # stops at the first
    assert live.current_subtask == 0


def test_retarget_feeds_the_given_masks_to_the_policy():
    policy, env = ScriptedPolicy([]), RecordingEnv()
    live = LiveRunner(policy, REGISTRY)
    live.tick(env)
    clicked = {"agentview": np.eye(8, dtype=bool)}
    live.retarget(0, lambda obs: clicked)
    t = live.tick(env)
    assert t.queried  # the chunk for the old target was dropped
    assert policy.masks[0][1]["agentview"].all()
    np.testing.assert_array_equal(policy.masks[-1][1]["agentview"], np.eye(8, dtype=bool))
    live.retarget(0, None)
    live.next_subtask()
    live.previous_subtask()
    live.tick(env)
    assert policy.masks[-1][1]["agentview"].all() and not live.retargeted(0)
