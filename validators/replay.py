"""Physics replay of label sets in a simulator, judged by the simulator.

For a label set at frame t: restore ``label.sim_state`` of t, execute its actions (the
approach, then the reused reference actions from the junction to the reference's end)
and ask the simulator whether the retarget subtask happened: grasp, the target lifted and
held (the replay then lifts the hand 6 cm with the gripper closed, since a grasp subtask
ends before the lift); release, the held object resting on or in the target region;
close, the drawer closed.

The simulator is anything with the :class:`ReplaySimulator` protocol; the validators
import no simulator. The demo scene's (MuJoCo, the scene's own controller) is
:func:`examples.replay_scene.open_scene`, which ``rrs validate --replay`` passes in.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import DatasetError

LIFT_STEPS = 12
LIFT_STEP = 0.005  # m per frame: 6 cm in 0.6 s at 20 Hz


class ReplayStep(Protocol):
    """What a simulator reports about one executed action."""

    @property
    def ik_converged(self) -> bool:
        """Whether the controller reached the commanded pose's joint solution."""
        ...

    @property
    def tracking_error(self) -> float:
        """Distance between commanded and measured TCP after the step, m."""
        ...


class ReplaySimulator(Protocol):
    """A physics scene that replays a dataset's actions and judges a subtask.

    ``set_state`` restores a ``label.sim_state`` vector and restarts the controller from
    the measured robot state; ``execute`` continues from where the previous call left the
    controller, one dataset frame per action.
    """

    def get_state(self) -> NDArray[np.float64]:
        """The full simulator state (S,), the layout of ``label.sim_state``."""
        ...

    def set_state(self, state: NDArray[np.float64]) -> None:
        """Restore ``state`` (S,) and restart the controller there."""
        ...

    def execute(self, actions: NDArray[np.float64]) -> Sequence[ReplayStep]:
        """Execute actions (T, A) in the dataset's convention; one report per action."""
        ...

    def lift(self) -> None:
        """Raise the closed hand (:data:`LIFT_STEPS` x :data:`LIFT_STEP`), the check that
        follows a grasp, in the simulator's own controller (EE-delta: :func:`lift_actions`)."""
        ...

    def subtask_done(self, action_type: str, target: str, obj: str = "") -> bool:
        """Whether the subtask ``action_type`` on ``target`` (holding ``obj``) happened."""
        ...


#: Opens the simulator of a dataset: (dataset root, its action space) -> a context manager
#: giving a :class:`ReplaySimulator` (e.g. :func:`examples.replay_scene.open_scene`).
SceneOpener = Callable[[Path, ActionSpace], AbstractContextManager[ReplaySimulator]]


@dataclass(frozen=True)
class Judge:
    """What the simulator is asked after the replay.

    Attributes:
        action_type: ``"grasp"``, ``"release"`` or ``"close"``.
        target: Target name (object grasped, place region, articulated object).
        held_object: The object carried, for release.
    """

    action_type: str
    target: str
    held_object: str = ""


@dataclass(frozen=True)
class ReplayOutcome:
    """The result of one replay.

    Attributes:
        label: What was replayed ("episode 1 frame 30 slot 0").
        method: Approach method (``"recorded"`` for a demo segment).
        action_type: The judged action type.
        success: Whether the simulator judges the subtask done.
        steps: Actions executed (lift excluded).
        max_tracking_error: Largest commanded-vs-measured TCP distance, m.
        ik_failures: Steps whose IK did not converge.
    """

    label: str
    method: str
    action_type: str
    success: bool
    steps: int
    max_tracking_error: float
    ik_failures: int


def lift_actions(space: ActionSpace, steps: int = LIFT_STEPS) -> NDArray[np.float64]:
    """Straight-up EE-delta actions with the gripper closed (steps, 7)."""
    a = np.zeros((steps, 7))
    a[:, 2] = LIFT_STEP / space.pos_scale
    a[:, 6] = space.gripper_closed
    return a


def replay_actions(
    sim: ReplaySimulator,
    state: NDArray[np.float64],
    actions: NDArray[np.float64],
    judge: Judge,
    *,
    space: ActionSpace,
    label: str = "",
    method: str = "",
) -> ReplayOutcome:
    """Restore ``state``, execute ``actions`` (T, A) and judge the subtask.

    Args:
        sim: The simulator (see :class:`ReplaySimulator`).
        state: ``label.sim_state`` of the start frame (S,).
        actions: Actions in the dataset convention (T, A).
        judge: The subtask to judge.
        space: The dataset's action space.
        label: Name for the outcome.
        method: Approach method for the outcome.
    """
    st = np.asarray(state, dtype=np.float64)
    if st.shape != sim.get_state().shape:
        raise DatasetError(
            f"{label}: sim_state has {st.size} values, the scene expects {sim.get_state().size}"
        )
    sim.set_state(st)
    reports = sim.execute(np.asarray(actions, dtype=np.float64))
    if judge.action_type == "grasp":
        sim.lift()
    done = sim.subtask_done(judge.action_type, judge.target, judge.held_object)
    return ReplayOutcome(
        label,
        method,
        judge.action_type,
        bool(done),
        len(reports),
        max((r.tracking_error for r in reports), default=0.0),
        sum(not r.ik_converged for r in reports),
    )


def success_table(outcomes: Iterable[ReplayOutcome]) -> dict[str, dict[str, float]]:
    """Success per approach method and per action type (and their combination)."""
    groups: dict[str, list[bool]] = {}
    for o in outcomes:
        for key in (
            f"method={o.method}",
            f"action_type={o.action_type}",
            f"method={o.method} action_type={o.action_type}",
        ):
            groups.setdefault(key, []).append(o.success)
    return {
        k: {"trials": float(len(v)), "successes": float(sum(v)), "rate": sum(v) / len(v)}
        for k, v in sorted(groups.items())
    }
