"""The gripper channel of a retargeted trajectory while the hand holds an object (Eq. 10 note).

After the junction the reference's recorded actions are reused unchanged *except* the
gripper channel while the hand holds an object: a label set must never command a release
before its own action's interaction. The reference was recorded in its own context (the
demo's ``close`` reference, for instance, was recorded with an empty, open hand), so
reusing its gripper values from a holding state would drop the object. Reconciliation keeps
the current hand state instead:

- a ``release`` reference: the held command on every action before the reference's
  interaction (a_{k*} .. a_{i_int - 1}); from the interaction on, the recorded values (the
  release itself);
- any other reference (``close``, ``open``, ...): the held command on every reused action;
  the hand lets go only in a release of its own.

With an empty hand the recorded values stay (an empty hand has nothing to drop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError

__all__ = ["GripperHold", "hold_gripper"]

#: The action type whose interaction is the hand letting go.
RELEASE = "release"


@dataclass(frozen=True)
class GripperHold:
    """Reconciled actions and what changed.

    Attributes:
        actions: The trajectory's actions (L, A) with the gripper channel (last column)
            reconciled, in the dataset's units.
        changed: Number of actions whose gripper value was replaced.
        until: Trajectory index up to which (exclusive) the held command is enforced.
    """

    actions: NDArray[np.float64]
    changed: int
    until: int


def hold_gripper(
    actions: NDArray[np.float64],
    *,
    holding: bool,
    held_command: float,
    action_type: str,
    interaction_step: int,
) -> GripperHold:
    """Keep the current hand state on the gripper channel until the label set's interaction.

    Args:
        actions: The synthesised trajectory's actions (L, A): approach, then the reused
            reference; the gripper value is the last column, dataset units.
        holding: Whether the hand holds an object at the start frame.
        held_command: The gripper value that keeps the hand closed on it (dataset units).
        action_type: The reference subtask's action type.
        interaction_step: Index of the reference's interaction within the trajectory
            (``T + i_int - k*``).

    Returns:
        The reconciled actions (a copy) and the count of replaced gripper values.
    """
    a = np.array(actions, dtype=np.float64, copy=True)
    if a.ndim != 2 or a.shape[1] < 1:
        raise ConfigError(f"actions must have shape (L, A) with A >= 1, got {a.shape}")
    if interaction_step < 0:
        raise ConfigError(f"interaction_step={interaction_step} must be >= 0")
    if not holding:
        return GripperHold(a, 0, 0)
    until = min(interaction_step, len(a)) if action_type == RELEASE else len(a)
    changed = int(np.count_nonzero(a[:until, -1] != held_command))
    a[:until, -1] = held_command
    return GripperHold(a, changed, until)
