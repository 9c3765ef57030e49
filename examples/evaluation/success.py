"""Success predicates of evaluation episodes, judged by the simulator."""

from __future__ import annotations

import enum
from collections.abc import Sequence

from examples.evaluation.splits import Condition
from examples.sim import TabletopSim
from examples.tasks import SubtaskSpec


class Outcome(enum.Enum):
    """How an evaluation episode ended.

    ``SUCCESS``: the goal's conditions held together. ``WHOLE_TASK``: the goal was reached but
    a forbidden effect held too (e.g. a decomposition episode in which the policy did the whole
    learned task). ``TIMEOUT``: the action budget ran out first. ``STOPPED``: the Progress Head
    declared every subtask complete but the goal did not hold after settling.
    """

    SUCCESS = "success"
    WHOLE_TASK = "whole_task"
    TIMEOUT = "timeout"
    STOPPED = "stopped"


def conditions_for(registry: Sequence[SubtaskSpec]) -> tuple[Condition, ...]:
    """The default predicate of a registry: every release and close effect holds at the end."""
    return tuple(Condition(s.action_type, s.target, s.obj) for s in registry
                 if s.action_type != "grasp")  # fmt: skip


def holds(sim: TabletopSim, condition: Condition) -> bool:
    """Whether the effect named by ``condition`` holds now (ignoring ``condition.holds``)."""
    return sim.subtask_done(condition.action_type, condition.target, condition.obj)


def goal_reached(sim: TabletopSim, success: Sequence[Condition]) -> bool:
    """Every required (``holds=True``) condition holds at once."""
    return all(holds(sim, c) for c in success if c.holds)


def violations(sim: TabletopSim, success: Sequence[Condition]) -> list[Condition]:
    """The forbidden (``holds=False``) conditions that hold now."""
    return [c for c in success if not c.holds and holds(sim, c)]


def judge(sim: TabletopSim, success: Sequence[Condition]) -> Outcome | None:
    """``SUCCESS`` or ``WHOLE_TASK`` once the goal is reached, else ``None`` (not decided)."""
    if not goal_reached(sim, success):
        return None
    return Outcome.WHOLE_TASK if violations(sim, success) else Outcome.SUCCESS
