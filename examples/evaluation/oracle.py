"""The harness check: ground-truth chunks and completion labels stand in for the policy.

:class:`OraclePolicy` answers every query with the demonstration's next ``H`` actions from
the current environment step (the last action repeats past the end, as the chunk labels
do) and the completion label of the runner's *current* subtask at that step
(:func:`annotators.progress.completion`: 1 from ``window`` seconds before the subtask's end).
Rolled out through the same :class:`~rain_model.runner.SubtaskRunner`, controller and
success predicates as a trained policy, it checks everything but the network: action
conversion, chunk execution, switching and the success judge. Expect about 100 %.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.progress import completion
from rain_model.configuration_rain import DeployConfig
from rain_model.policy import PolicyOutput
from rrs.core.errors import ConfigError


class OraclePolicy:
    """A :class:`rain_model.runner.Predictor` replaying one demonstration.

    Args:
        actions: Demonstrated actions (T, A), dataset units.
        subtask_ends: Last frame of each registry subtask, episode-local.
        fps: Frame rate, Hz.
        window: Completion window, s (the dataset's ``completion_window``).
        clock: Returns the number of actions executed so far (the frame index).
        subtask: Returns the runner's current registry index.
        chunk_size: Actions per chunk H.
    """

    def __init__(self, actions: NDArray[np.floating], subtask_ends: Sequence[int], *, fps: float,
                 window: float, clock: Callable[[], int], subtask: Callable[[], int],
                 chunk_size: int = 16) -> None:  # fmt: skip
        a = np.asarray(actions, dtype=np.float64)
        if a.ndim != 2 or not len(a) or not subtask_ends:
            raise ConfigError(f"oracle needs actions (T, A) and subtask ends, got {a.shape}, "
                              f"{list(subtask_ends)}")  # fmt: skip
        self.actions, self.ends = a, [int(e) for e in subtask_ends]
        self.fps, self.window, self.chunk_size = float(fps), float(window), int(chunk_size)
        self.clock, self.subtask = clock, subtask

    def completion_now(self) -> float:
        """Completion label of the current subtask at the current frame."""
        k = min(self.subtask(), len(self.ends) - 1)
        return float(completion(np.array([self.clock()]), self.ends[k], self.fps, self.window)[0])

    def predict(self, observation: Mapping[str, Any], action_type: str | int,
                masks: Mapping[str, Any] | None = None) -> PolicyOutput:  # fmt: skip
        """The next ``H`` demonstrated actions and the completion label."""
        t = self.clock()
        idx = np.minimum(np.arange(t, t + self.chunk_size), len(self.actions) - 1)
        return PolicyOutput(self.actions[idx], np.zeros((8, 3)), self.completion_now(), 0.0, 0.0)

    def progress(self, observation: Mapping[str, Any], action_type: str | int,
                 masks: Mapping[str, Any] | None = None) -> float:  # fmt: skip
        """The completion label."""
        return self.completion_now()


def oracle_rollout(env: Any, registry: Sequence[Any], actions: NDArray[np.floating],
                   subtask_ends: Sequence[int], *, fps: float, window: float,
                   max_env_steps: int, deploy: DeployConfig | None = None) -> Any:  # fmt: skip
    """Run :class:`~rain_model.runner.SubtaskRunner` with an :class:`OraclePolicy` in ``env``.

    ``env`` is a :class:`~rain_model.runner.RainEnv` with an ``env_steps`` counter, already
    reset to the demonstration's first state. Returns the runner's ``RunResult``.
    """
    from rain_model.runner import SubtaskRunner

    holder: list[SubtaskRunner] = []
    oracle = OraclePolicy(actions, subtask_ends, fps=fps, window=window,
                          clock=lambda: int(env.env_steps),
                          subtask=lambda: holder[0].current_subtask)  # fmt: skip
    runner = SubtaskRunner(oracle, list(registry), deploy=deploy)
    holder.append(runner)
    return runner.run(env, max_env_steps=max_env_steps)


def oracle_split(split: Any, *, window: float, sim: Any = None,
                 deploy: DeployConfig | None = None, action_space: Any = None) -> Any:  # fmt: skip
    """Closed-loop results of the oracle on every episode of ``split`` (a ``SplitResult``).

    Each episode is first solved by the scripted demonstrator (physics only) for its actions
    (in ``action_space``, default EE deltas) and subtask ends, then reset to its layout and
    rolled out as a policy would be, through the controller of that action space.
    """
    from examples.demonstrator import Demonstrator, DemoStatus
    from examples.evaluation.closed_loop import EpisodeResult, SplitResult
    from examples.evaluation.env import EpisodeEnded, SimEnv
    from examples.evaluation.success import Outcome
    from examples.sim import TabletopSim
    from rain_model.runner import RunStatus

    class _BlindEnv(SimEnv):
        """The scene without rendering: the oracle looks at nothing."""

        def observe(self) -> dict[str, Any]:
            return {}

        def target_masks(self, subtask: Any) -> dict[str, Any]:
            key = (subtask.action_type, subtask.target)
            if self._last_spec is not None and key != self._last_spec:
                self.subtasks_reached += 1
            self._last_spec, self.queries = key, self.queries + 1
            return {}

    own = sim is None
    sim = sim or TabletopSim()
    try:
        demo = Demonstrator(sim, render_size=None, action_space=action_space)
        env, results = _BlindEnv(sim, action_space=action_space), []
        for spec in split.episodes:
            ep = demo.run(spec.task, spec.layout)
            if ep.status is not DemoStatus.SUCCESS:
                results.append(EpisodeResult(spec.id, spec.kind, Outcome.TIMEOUT, 0, 0, 0))
                continue
            env.reset(spec)
            completed = 0
            try:
                res = oracle_rollout(env, spec.registry, ep.actions, [s.end for s in ep.subtasks],
                                     fps=sim.fps, window=window,
                                     max_env_steps=spec.max_env_steps, deploy=deploy)  # fmt: skip
                completed = res.subtasks_completed
                if res.status is RunStatus.COMPLETED:
                    env.retreat()
                    outcome = Outcome.STOPPED
                else:
                    outcome = Outcome.TIMEOUT
            except EpisodeEnded:
                outcome = env.outcome or Outcome.SUCCESS
                completed = env.subtasks_reached
            results.append(EpisodeResult(spec.id, spec.kind, outcome, env.env_steps, env.queries,
                                         completed))  # fmt: skip
    finally:
        if own:
            sim.close()
    return SplitResult(split.name, tuple(results))
