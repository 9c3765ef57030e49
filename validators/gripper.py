"""Gripper consistency of a retarget label set (numpy only; written apart from the producer).

The contract (DESIGN.md sec. 3, Eq. 10 note): after the junction the reference's recorded
actions are reused unchanged except the gripper channel while the hand holds an object,
which keeps the held (closed) command until the label set's own interaction; only a
``release`` lets go, at its interaction. So, for a label set at frame t with hand state h:

- every approach action commands the gripper as h is (closed when holding, open when
  empty);
- while holding, every chunk action before the interaction step ``T + i_int - k*`` is on
  the closed side of the gripper range (for a non-release label set: every chunk action).

"On the closed side" is nearer the closed value than the open one, so the check holds in
any gripper units (-1/+1, metres, 0..100).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class GripperRange:
    """The dataset's gripper action values (its own units)."""

    open: float
    closed: float

    def closed_side(self, values: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Which values are nearer the closed command than the open one."""
        v = np.asarray(values, dtype=float)
        return np.abs(v - self.closed) < np.abs(v - self.open)


def held_actions(
    approach: NDArray[np.float64],
    recorded: NDArray[np.float64],
    *,
    holding: bool,
    closed: float,
    release: bool,
    interaction_step: int,
    column: int = -1,
) -> NDArray[np.float64]:
    """What the label set commands: the approach, then the recorded actions, gripper held.

    Args:
        approach: Approach actions (T, A).
        recorded: The reference's recorded actions from the junction on (R, A).
        holding: Hand holds an object at t.
        closed: The closed gripper command.
        release: The reference is a release (it lets go at its interaction).
        interaction_step: T + i_int - k*.
        column: The gripper's column in ``action``.

    Returns:
        (T + R, A) actions.
    """
    out = np.vstack([np.asarray(approach, float), np.asarray(recorded, float)])
    if holding:
        stop = min(max(interaction_step, 0), len(out)) if release else len(out)
        out[:stop, column] = closed
    return out


def gripper_failure(
    chunk: NDArray[np.float64],
    *,
    approach_steps: int,
    holding: bool,
    release: bool,
    interaction_step: int,
    grip: GripperRange,
    column: int = -1,
) -> str:
    """Why the chunk's gripper channel (``column``) disagrees with the hand ("" if it agrees)."""
    g = np.asarray(chunk, dtype=float)[:, column]
    closed = grip.closed_side(g)
    n_app = min(approach_steps, len(g))
    want = closed[:n_app] if holding else ~closed[:n_app]
    if not np.all(want):
        i = int(np.flatnonzero(~want)[0])
        hand = "holding" if holding else "empty"
        return f"approach step {i} commands the gripper {g[i]:.3g} with a {hand} hand"
    if holding:
        stop = min(interaction_step, len(g)) if release else len(g)
        bad = np.flatnonzero(~closed[:stop])
        if bad.size:
            i = int(bad[0])
            return (
                f"chunk step {i} commands a release ({g[i]:.3g}) while holding, before the "
                f"label set's interaction at step {interaction_step}"
            )
    return ""
