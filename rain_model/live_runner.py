"""The subtask runner one action at a time, for a person watching: pause, step, override.

:class:`LiveRunner` does what :meth:`rain_model.runner.SubtaskRunner.run` does (a query
per chunk, its first ``execute_actions`` actions executed, the Progress Head read between
them, a switch at ``switch_consecutive`` readings at or above ``switch_threshold``), but
:meth:`LiveRunner.tick` executes one action and returns, so a dashboard can draw every
frame, and between ticks a person may:

- move to the next or the previous subtask (:meth:`next_subtask`, :meth:`previous_subtask`;
  the chunk in flight is dropped and the policy is queried again);
- retarget a subtask (:meth:`retarget`): its masks then come from a function of the
  observation (a clicked object's point-prompt mask) instead of ``env.target_masks``.

Ticked until done, it executes the same actions and makes the same switches as ``run``
(tests/rain_model/test_live_runner.py).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dataset_tools.subtask_spec import SubtaskSpec
from rain_model.configuration_rain import DeployConfig
from rain_model.policy import PolicyOutput
from rain_model.runner import Predictor, RainEnv, SubtaskRunner, SwitchEvent
from rrs.core.errors import ConfigError

#: Masks of a retargeted subtask: observation -> binary mask (H, W) per view.
MaskFn = Callable[[Mapping[str, Any]], Mapping[str, np.ndarray]]


@dataclass(frozen=True)
class Tick:
    """What one :meth:`LiveRunner.tick` did.

    Attributes:
        subtask: Registry index after the tick (``len(registry)``: every subtask done).
        env_steps: Actions executed so far.
        completion: The last completion reading.
        queried: Whether the policy was queried (a new chunk and plan).
        switched: Whether the Progress Head moved to the next subtask.
    """

    subtask: int
    env_steps: int
    completion: float
    queried: bool
    switched: bool


class LiveRunner(SubtaskRunner):
    """A :class:`SubtaskRunner` that executes one action per :meth:`tick`."""

    def __init__(self, policy: Predictor, registry: Sequence[SubtaskSpec], *,
                 deploy: DeployConfig | None = None) -> None:  # fmt: skip
        super().__init__(policy, registry, deploy=deploy)
        self._overrides: dict[int, MaskFn] = {}
        self.reset()

    def reset(self) -> None:
        """Back to the first subtask, no readings, no chunk in flight (retargets kept)."""
        self._current, self._streak = 0, 0
        self._completions: list[float] = []
        self._subtask_readings: list[float] = []
        self._switches: list[SwitchEvent] = []
        self._pending: list[np.ndarray] = []
        self._executed = 0  # actions of the current chunk executed
        self.env_steps = 0
        self.last_output: PolicyOutput | None = None
        self.last_masks: Mapping[str, np.ndarray] = {}

    @property
    def done(self) -> bool:
        """Whether every subtask was switched past."""
        return self._current >= len(self.registry)

    @property
    def completions(self) -> tuple[float, ...]:
        """Every completion reading so far, in order."""
        return tuple(self._completions)

    @property
    def switches(self) -> tuple[SwitchEvent, ...]:
        """The Progress Head's switches so far (manual ones are not listed)."""
        return tuple(self._switches)

    def retarget(self, index: int, masks: MaskFn | None) -> None:
        """Masks of subtask ``index`` from ``masks`` (``None``: the environment's again)."""
        if masks is None:
            self._overrides.pop(index, None)
        else:
            self._overrides[index] = masks
        if index == self._current:
            self._pending = []

    def retargeted(self, index: int) -> bool:
        """Whether subtask ``index`` has its masks from :meth:`retarget`."""
        return index in self._overrides

    def next_subtask(self) -> None:
        """Skip to the next subtask (a manual switch)."""
        self._go(min(self._current + 1, len(self.registry)))

    def previous_subtask(self) -> None:
        """Go back to the previous subtask."""
        self._go(max(self._current - 1, 0))

    def _go(self, index: int) -> None:
        self._current, self._streak, self._subtask_readings = index, 0, []
        self._pending = []

    def _masks(self, env: RainEnv, obs: Mapping[str, Any], spec: SubtaskSpec
               ) -> Mapping[str, np.ndarray]:  # fmt: skip
        fn = self._overrides.get(self._current)
        self.last_masks = env.target_masks(spec) if fn is None else fn(obs)
        return self.last_masks

    def tick(self, env: RainEnv) -> Tick:
        """Query if no chunk is in flight, then execute one action (none once done)."""
        queried = switched = False
        if not self.done and not self._pending:
            spec = self.registry[self._current]
            obs = self._observe(env, spec)
            out = self.policy.predict(obs, spec.action_type, self._masks(env, obs, spec))
            self.last_output, queried = out, True
            if self._judge(out.completion, self.env_steps):
                return self._tick(queried, True)
            chunk = list(out.chunk[: self.deploy.execute_actions])
            if not chunk:
                raise ConfigError("the policy returned an empty action chunk")
            self._pending, self._executed = chunk, 0
        if self.done:
            return self._tick(queried, False)
        spec = self.registry[self._current]
        env.step(self._pending.pop(0))
        self.env_steps += 1
        self._executed += 1
        if self._pending and self._executed % self.deploy.progress_every == 0:
            obs = self._observe(env, spec)
            c = self.policy.progress(obs, spec.action_type, self._masks(env, obs, spec))
            switched = self._judge(c, self.env_steps)
            if switched:
                self._pending = []
        return self._tick(queried, switched)

    def _tick(self, queried: bool, switched: bool) -> Tick:
        last = self._completions[-1] if self._completions else 0.0
        return Tick(self._current, self.env_steps, last, queried, switched)
