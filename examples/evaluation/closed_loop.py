"""Closed-loop evaluation: roll a RAIN policy out on a split's episodes and count successes.

Each episode: reset the scene to its layout, seed the policy's flow noise with the episode's
seed, and run :class:`rain_model.runner.SubtaskRunner` on its registry (subtasks switch on
the Progress Head: completion >= 0.7 on two consecutive queries) for at most
``max_env_steps`` actions. The rollout ends at the first step at which the goal holds
(:class:`~examples.evaluation.success.Outcome` ``SUCCESS``, or ``WHOLE_TASK`` when a
forbidden effect holds too); when the runner declares every subtask complete first, the arm
does what the demonstrator does before it is judged (:meth:`SimEnv.retreat`: the gripper
finishes its motion, then the hand lifts for ``settle_steps`` frames) before the episode
counts as ``STOPPED``: the last release is declared complete while the fingers still touch
the object, which does not yet "rest on the plate".
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import TYPE_CHECKING

from tqdm import tqdm

from examples.evaluation.env import EpisodeEnded, SimEnv
from examples.evaluation.splits import EpisodeSpec, Split
from examples.evaluation.success import Outcome
from examples.sim import TabletopSim

if TYPE_CHECKING:
    from rain_model.policy import RainPolicy


@dataclass(frozen=True)
class EpisodeResult:
    """One rollout.

    Attributes:
        episode: The episode's id. kind: its shift kind.
        outcome: How it ended.
        env_steps: Actions executed (20 Hz frames).
        policy_queries: Policy calls.
        subtasks_completed: Registry entries the runner switched past.
    """

    episode: str
    kind: str
    outcome: Outcome
    env_steps: int
    policy_queries: int
    subtasks_completed: int

    @property
    def success(self) -> bool:
        """Whether the episode succeeded."""
        return self.outcome is Outcome.SUCCESS


@dataclass(frozen=True)
class SplitResult:
    """Every rollout of one split."""

    split: str
    episodes: tuple[EpisodeResult, ...]

    @property
    def success_rate(self) -> float:
        """Fraction of successful episodes (0 for an empty result)."""
        n = len(self.episodes)
        return sum(e.success for e in self.episodes) / n if n else 0.0

    def outcomes(self) -> dict[str, int]:
        """Episode count per outcome."""
        return dict(Counter(e.outcome.value for e in self.episodes))


def run_episode(policy: RainPolicy, env: SimEnv, episode: EpisodeSpec, *,
                settle_steps: int = 10) -> EpisodeResult:  # fmt: skip
    """Roll ``policy`` out on one episode in ``env``."""
    from rain_model.runner import RunStatus, SubtaskRunner

    env.reset(episode)
    policy.generator.manual_seed(episode.seed)
    runner = SubtaskRunner(policy, list(episode.registry), deploy=policy.config.deploy)
    completed = 0
    try:
        result = runner.run(env, max_env_steps=episode.max_env_steps)
        completed = result.subtasks_completed
        if result.status is RunStatus.COMPLETED:
            env.retreat(lift_steps=settle_steps)
            outcome = Outcome.STOPPED
        else:
            outcome = Outcome.TIMEOUT
    except EpisodeEnded:
        outcome = env.outcome or Outcome.SUCCESS
        completed = max(completed, env.subtasks_reached)
    return EpisodeResult(episode.id, episode.kind, outcome, env.env_steps, env.queries,
                         completed)  # fmt: skip


def evaluate_split(policy: RainPolicy, split: Split, *, sim: TabletopSim | None = None,
                   render_size: int = 64, max_episodes: int | None = None,
                   settle_steps: int = 10, progress: bool = False) -> SplitResult:  # fmt: skip
    """Closed-loop results of ``policy`` on (the first ``max_episodes`` of) ``split``."""
    episodes = split.episodes[:max_episodes] if max_episodes else split.episodes
    own = sim is None
    sim = sim or TabletopSim()
    try:
        env = SimEnv(sim, views=policy.config.model.views, render_size=render_size,
                     action_space=policy.config.model.action_space)  # fmt: skip
        bar = tqdm(episodes, desc=f"closed loop {split.name}", unit="ep", disable=not progress)
        results = tuple(run_episode(policy, env, ep, settle_steps=settle_steps) for ep in bar)
    finally:
        if own:
            sim.close()
    return SplitResult(split.name, results)
