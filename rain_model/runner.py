"""Multi-subtask rollouts with automatic switching, as the paper deploys RAIN.

At each policy step the runner observes, queries the policy for the current subtask and
counts the steps whose completion is at least ``switch_threshold`` (0.7) in a row. At
``switch_consecutive`` (2) such steps it moves to the next subtask of the registry and
queries again at once; otherwise it executes the first ``execute_actions`` (8) actions of the
chunk. The environment is anything with ``observe``, ``target_masks`` and ``step`` (a MuJoCo
scene, a real robot, or a test double).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from dataset_tools.rain_meta import RainMeta
from rain_model.configuration_rain import DeployConfig
from rain_model.policy import PolicyOutput
from rrs.errors import ConfigError


@dataclass(frozen=True)
class SubtaskSpec:
    """One registry entry: what to do and to which target."""

    action_type: str
    target: str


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


class RunStatus(enum.Enum):
    """How a rollout ended."""

    COMPLETED = "completed"
    OUT_OF_STEPS = "out_of_steps"


@dataclass(frozen=True)
class SwitchEvent:
    """A subtask the Progress Head declared complete."""

    subtask: int
    policy_step: int
    env_step: int


@dataclass(frozen=True)
class RunResult:
    """Outcome of :meth:`SubtaskRunner.run`.

    Attributes:
        status: Completed every subtask, or ran out of environment steps.
        subtasks_completed: Number of subtasks switched past.
        env_steps: Actions executed.
        completions: Completion probability of every policy step, in order.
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

    def run(self, env: RainEnv, *, max_env_steps: int) -> RunResult:
        """Roll out until every subtask is complete or ``max_env_steps`` actions ran."""
        d = self.deploy
        current, streak, env_steps = 0, 0, 0
        completions: list[float] = []
        switches: list[SwitchEvent] = []
        while env_steps < max_env_steps:
            spec = self.registry[current]
            out = self.policy.predict(env.observe(), spec.action_type, env.target_masks(spec))
            completions.append(out.completion)
            streak = streak + 1 if out.completion >= d.switch_threshold else 0
            if streak >= d.switch_consecutive:
                switches.append(SwitchEvent(current, len(completions) - 1, env_steps))
                current, streak = current + 1, 0
                if current == len(self.registry):
                    return RunResult(
                        RunStatus.COMPLETED, current, env_steps, tuple(completions), tuple(switches)
                    )
                continue
            if len(out.chunk) == 0:
                raise ConfigError("the policy returned an empty action chunk")
            for action in out.chunk[: d.execute_actions]:
                if env_steps >= max_env_steps:
                    break
                env.step(action)
                env_steps += 1
        return RunResult(
            RunStatus.OUT_OF_STEPS, current, env_steps, tuple(completions), tuple(switches)
        )
