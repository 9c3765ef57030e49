"""Multi-subtask rollouts with automatic switching, as the paper deploys RAIN.

At each query the runner observes and asks the policy for a chunk for the current subtask,
then executes its first ``execute_actions`` (8) actions. Completion is judged at every
control step: the query's own completion at the chunk's first state, and the Progress Head
alone (``policy.progress``, no flow sampling) after every ``progress_every`` (1) executed
actions. At ``switch_consecutive`` (2) evaluations in a row at or above ``switch_threshold``
(0.7) of what ``deploy.completion_filter`` makes of the subtask's readings (default: the raw
readings, the paper's; :mod:`rain_model.completion_filter`) it moves to the next subtask of
the registry, dropping the rest of the chunk, and
queries again at once. (Judging only at queries, every 8 frames, never switches on labels
that are 1 in the last 0.25 s of a subtask: two queries never both fall in the window.)
The environment is anything with ``observe``, ``target_masks`` and ``step`` (a MuJoCo
scene, a real robot, or a test double).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from dataset_tools.rain_meta import RainMeta
from dataset_tools.subtask_spec import SubtaskSpec
from rain_model.completion_filter import filtered
from rain_model.configuration_rain import PRIVILEGED_TARGET, DeployConfig
from rain_model.policy import PolicyOutput
from rrs.core.errors import ConfigError


def registry_from_meta(meta: RainMeta, episode: int) -> list[SubtaskSpec]:
    """The subtask sequence of a recorded episode, as a registry."""
    return [SubtaskSpec(s.action_type, s.target) for s in meta.episode_subtasks(episode)]


class RainEnv(Protocol):
    """What the runner needs from an environment."""

    def observe(self) -> Mapping[str, Any]:
        """Images per view and ``observation.state``."""
        ...

    def target_masks(self, subtask: SubtaskSpec) -> Mapping[str, np.ndarray]:
        """Binary target mask (H, W) per view for ``subtask``."""
        ...

    def step(self, action: np.ndarray) -> None:
        """Apply one action (A,)."""
        ...


class Predictor(Protocol):
    """What the runner needs from a policy (``RainPolicy`` satisfies it)."""

    def predict(
        self,
        observation: Mapping[str, Any],
        action_type: str | int,
        masks: Mapping[str, Any] | None = None,
    ) -> PolicyOutput: ...

    def progress(
        self,
        observation: Mapping[str, Any],
        action_type: str | int,
        masks: Mapping[str, Any] | None = None,
    ) -> float:
        """Completion probability only (called between queries)."""
        ...


class RunStatus(enum.Enum):
    """How a rollout ended."""

    COMPLETED = "completed"
    OUT_OF_STEPS = "out_of_steps"


@dataclass(frozen=True)
class SwitchEvent:
    """A subtask the Progress Head declared complete."""

    subtask: int
    policy_step: int  # index into RunResult.completions of the deciding evaluation
    env_step: int


@dataclass(frozen=True)
class RunResult:
    """Outcome of :meth:`SubtaskRunner.run`.

    Attributes:
        status: Completed every subtask, or ran out of environment steps.
        subtasks_completed: Number of subtasks switched past.
        env_steps: Actions executed.
        completions: Every completion evaluation (queries and Progress-Head-only), in order.
        switches: When each subtask was declared complete.
    """

    status: RunStatus
    subtasks_completed: int
    env_steps: int
    completions: tuple[float, ...]
    switches: tuple[SwitchEvent, ...]


class SubtaskRunner:
    """Executes a registry of subtasks with a policy, switching on the Progress Head."""

    def __init__(
        self,
        policy: Predictor,
        registry: Sequence[SubtaskSpec],
        *,
        deploy: DeployConfig | None = None,
    ):
        if not registry:
            raise ConfigError("registry is empty: give at least one SubtaskSpec")
        self.policy, self.registry = policy, list(registry)
        self.deploy = deploy or DeployConfig()

    @property
    def current_subtask(self) -> int:
        """Registry index of the subtask being executed (during :meth:`run`)."""
        return getattr(self, "_current", 0)

    def run(self, env: RainEnv, *, max_env_steps: int) -> RunResult:
        """Roll out until every subtask is complete or ``max_env_steps`` actions ran."""
        d = self.deploy
        self._current, self._streak = 0, 0
        self._completions: list[float] = []
        self._subtask_readings: list[float] = []  # what the completion filter reads
        self._switches: list[SwitchEvent] = []
        env_steps = 0
        while env_steps < max_env_steps:
            spec = self.registry[self._current]
            out = self.policy.predict(self._observe(env, spec), spec.action_type,
                                      env.target_masks(spec))  # fmt: skip
            if self._judge(out.completion, env_steps):
                if self._current == len(self.registry):
                    return self._result(RunStatus.COMPLETED, env_steps)
                continue
            if len(out.chunk) == 0:
                raise ConfigError("the policy returned an empty action chunk")
            chunk = out.chunk[: d.execute_actions]
            for i, action in enumerate(chunk, start=1):
                if env_steps >= max_env_steps:
                    break
                env.step(action)
                env_steps += 1
                if i < len(chunk) and i % d.progress_every == 0:
                    c = self.policy.progress(self._observe(env, spec), spec.action_type,
                                             env.target_masks(spec))  # fmt: skip
                    if self._judge(c, env_steps):
                        break
            if self._current == len(self.registry):
                return self._result(RunStatus.COMPLETED, env_steps)
        return self._result(RunStatus.OUT_OF_STEPS, env_steps)

    def _observe(self, env: RainEnv, spec: SubtaskSpec) -> Mapping[str, Any]:
        """``env.observe()``, with the true interaction point for a privileged policy (the
        environment then needs ``target_point(subtask)``, as the MuJoCo scene has)."""
        obs = env.observe()
        if not getattr(self.policy, "needs_target_point", False):
            return obs
        return {**obs, PRIVILEGED_TARGET: env.target_point(spec)}  # type: ignore[attr-defined]

    def _judge(self, completion: float, env_steps: int) -> bool:
        """Count one evaluation; True when it switched to the next subtask."""
        d = self.deploy
        self._completions.append(float(completion))
        self._subtask_readings.append(float(completion))
        value = filtered(self._subtask_readings[-3:], d.completion_filter)[-1]
        self._streak = self._streak + 1 if value >= d.switch_threshold else 0
        if self._streak < d.switch_consecutive:
            return False
        self._switches.append(SwitchEvent(self._current, len(self._completions) - 1, env_steps))
        self._current, self._streak, self._subtask_readings = self._current + 1, 0, []
        return True

    def _result(self, status: RunStatus, env_steps: int) -> RunResult:
        return RunResult(status, self._current, env_steps, tuple(self._completions),
                         tuple(self._switches))  # fmt: skip
