"""Physics replay of label sets in the demo scene (MuJoCo), judged by the simulator.

For a label set at frame t: restore ``label.sim_state`` of t, execute its actions (the
approach, then the reused reference actions from the junction to the reference's end)
with the scene's EE-delta controller (:class:`examples.controller.EEDeltaController`),
and ask the simulator whether the retarget subtask happened (:meth:`TabletopSim.subtask_done`):
grasp, the target lifted and held (the replay then lifts the hand 6 cm with the gripper
closed, since a grasp subtask ends before the lift); release, the held object resting on
or in the target region; close, the drawer closed.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import RAIN_DIR, ActionSpace
from rrs.errors import DatasetError

LIFT_STEPS = 12
LIFT_STEP = 0.005  # m per frame: 6 cm in 0.6 s at 20 Hz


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


def scene_sim(root: Path) -> Any:
    """A :class:`examples.sim.TabletopSim` on the scene stored with the dataset."""
    import mujoco

    from examples.sim import TabletopSim

    xml = Path(root) / RAIN_DIR / "scene.xml"
    if not xml.is_file():
        raise DatasetError(f"{root}: no {RAIN_DIR}/scene.xml; physics replay needs the scene")
    return TabletopSim(model=mujoco.MjModel.from_xml_path(str(xml)))


def replay_actions(
    sim: Any,
    state: NDArray[np.float64],
    actions: NDArray[np.float64],
    judge: Judge,
    *,
    space: ActionSpace,
    robot: Any = None,
    label: str = "",
    method: str = "",
) -> ReplayOutcome:
    """Restore ``state``, execute ``actions`` (T, 7) and judge the subtask.

    Args:
        sim: A :class:`examples.sim.TabletopSim`.
        state: ``label.sim_state`` of the start frame.
        actions: EE-delta actions in the dataset convention.
        judge: The subtask to judge.
        space: The dataset's action space.
        robot: Arm kinematics (default: the Panda).
        label: Name for the outcome.
        method: Approach method for the outcome.
    """
    from examples.controller import EEDeltaController

    st = np.asarray(state, dtype=np.float64)
    if st.shape != sim.get_state().shape:
        raise DatasetError(
            f"{label}: sim_state has {st.size} values, the scene expects {sim.get_state().size}"
        )
    sim.set_state(st)
    ctl = EEDeltaController(sim, robot, space)
    reports = ctl.run(np.asarray(actions, dtype=np.float64))
    if judge.action_type == "grasp":
        ctl.run(lift_actions(space))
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
