"""Checks of every accepted retarget label set against the dataset it lives in.

A label set is a ``label.rrs.*`` slot plus its row in the candidate report (the approach
actions, the junction). Checks:

- ``label_sets.report``: valid slots and accepted report rows are the same set, with the
  same reference subtask, action type and target;
- ``label_sets.rules``: the candidate rules, re-derived from the labels alone: a future
  subtask of the same episode, an action type the hand state permits, not the original
  completion edge, a release never to the current place target, the interaction point
  >= 3 cm from the EE;
- ``label_sets.chunks``: the stored chunk is the approach actions followed by the recorded
  actions from the junction on (the first H, padded), the gripper held closed while the
  hand holds an object (:func:`validators.gripper.held_actions`);
- ``label_sets.gripper``: gripper consistency over the whole chunk
  (:func:`validators.gripper.gripper_failure`): never a release before the label set's
  own interaction while the hand holds an object;
- ``trajectory.*``: :func:`validators.trajectory.check_trajectory` on each.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.rain_meta import Subtask
from validators.gripper import GripperRange, gripper_failure, held_actions
from validators.loading import DatasetView
from validators.report import CheckResult, tally, tally_per_check
from validators.trajectory import CHECKS, LabelSetTrajectory, TrajectoryTolerances, check_trajectory

_METHODS = {code: name for name, code in schema.APPROACH_METHOD_CODES.items()}


@dataclass(frozen=True)
class LabelSetRef:
    """One accepted label set: where it is and what the report says about it."""

    episode: int
    frame: int
    row: int
    slot: int
    reference: Subtask
    junction_frame: int
    approach: NDArray[np.float64]
    held_object: str
    method: str

    @property
    def label(self) -> str:
        """Its address, for messages."""
        return f"episode {self.episode} frame {self.frame} slot {self.slot}"

    @property
    def interaction_step(self) -> int:
        """Index of the reference's interaction in the label set's trajectory."""
        return len(self.approach) + self.reference.interaction_frame - self.junction_frame


def label_sets(view: DatasetView) -> Iterator[LabelSetRef]:
    """The accepted label sets of the report, in report order."""
    rep = view.report or {}
    a_dim = view.info.features[schema.ACTION].shape[0]
    for i, ok in enumerate(rep.get("accepted", [])):
        if not ok:
            continue
        ep, t = int(rep["episode"][i]), int(rep["frame"][i])
        ref = view.subtask(ep, int(rep["subtask"][i]))
        if ref is None:
            continue  # reported by check_report
        approach = np.asarray(rep["approach"][i], dtype=np.float64).reshape(-1, a_dim)
        row, slot = view.spans[ep][0] + t, int(rep["slot"][i])
        code = int(view.columns[schema.RRS_METHOD][row, slot])
        yield LabelSetRef(
            ep,
            t,
            row,
            slot,
            ref,
            int(rep["junction_frame"][i]),
            approach,
            str(rep["held_object"][i]),
            _METHODS.get(code, f"code {code}"),
        )


def check_report(view: DatasetView, sets: list[LabelSetRef]) -> CheckResult:
    """Valid slots <-> accepted report rows, with matching fields."""
    c, bad = view.columns, []
    valid = c[schema.RRS_VALID] > 0.5
    seen = np.zeros_like(valid)
    for s in sets:
        if not valid[s.row, s.slot]:
            bad.append(f"{s.label}: accepted in the report, empty in the dataset")
            continue
        seen[s.row, s.slot] = True
        want = (
            s.reference.index,
            view.meta.action_types.index(s.reference.action_type),
            s.reference.target_id,
        )
        got = tuple(
            int(c[k][s.row, s.slot])
            for k in (schema.RRS_REFERENCE, schema.RRS_ACTION_TYPE, schema.RRS_TARGET_ID)
        )
        if got != want:
            bad.append(f"{s.label}: (subtask, action type, target) {got} != report {want}")
    extra = np.argwhere(valid & ~seen)
    bad += [f"row {int(r)} slot {int(k)}: valid but not in the report" for r, k in extra[:5]]
    return tally("label_sets.report", bad, int(valid.sum()), what="label sets")


def _rule_failure(view: DatasetView, s: LabelSetRef, rules: dict[str, Any]) -> str:
    c = view.columns
    cur_i, hand = int(c[schema.SUBTASK][s.row]), int(c[schema.HAND_STATE][s.row])
    rows = view.meta.episode_subtasks(s.episode)
    cur = next(r for r in rows if r.index == cur_i)
    ref = s.reference
    allowed = rules["holding_actions"] if hand == 1 else rules["empty_actions"]
    original_next = cur.index if s.frame <= cur.interaction_frame else cur.index + 1
    place = (
        next(
            (
                r.target
                for r in rows
                if r.index >= cur.index
                and r.action_type == "release"
                and r.held_object == s.held_object
            ),
            None,
        )
        if hand == 1
        else None
    )
    ee = c[schema.EE_POSE][view.episode_rows(s.episode), :3]
    dist = float(np.linalg.norm(ee[ref.interaction_frame] - ee[s.frame]))
    checks = [
        (ref.index > cur.index, f"subtask {ref.index} is not after the current {cur.index}"),
        (ref.action_type in allowed, f"{ref.action_type!r} with hand state {hand}"),
        (ref.index != original_next, f"subtask {ref.index} is the original edge"),
        (
            ref.action_type != "release" or ref.target != place,
            f"release to the current place target {place!r}",
        ),
        (dist >= rules["min_distance"] - 1e-9, f"interaction point {100 * dist:.1f} cm away"),
    ]
    return next((f"{s.label}: {msg}" for ok, msg in checks if not ok), "")


def check_rules(view: DatasetView, sets: list[LabelSetRef], rules: dict[str, Any]) -> CheckResult:
    """The candidate rules hold for every label set."""
    bad = [m for m in (_rule_failure(view, s, rules) for s in sets) if m]
    return tally("label_sets.rules", bad, len(sets), what="label sets")


def gripper_column(view: DatasetView) -> int:
    """The gripper's column in ``action``: last for EE-delta, by name for joint-absolute."""
    if view.meta.action_space.kind != "joint_absolute":
        return -1
    names = list(view.info.features[schema.ACTION].names)
    want = str(view.meta.robot.get("gripper_feature", ""))
    return names.index(want) if want in names else -1


def commanded_actions(view: DatasetView, s: LabelSetRef) -> NDArray[np.float64]:
    """Everything the label set commands: approach, then the reused reference, gripper held."""
    c = view.columns
    rows = view.episode_rows(s.episode)
    recorded = c[schema.ACTION][rows][s.junction_frame : s.reference.end + 1]
    return held_actions(
        s.approach,
        recorded.astype(np.float64),
        holding=int(c[schema.HAND_STATE][s.row]) == 1,
        closed=float(view.meta.action_space.gripper_closed),
        release=s.reference.action_type == "release",
        interaction_step=s.interaction_step,
        column=gripper_column(view),
    )


def check_gripper(view: DatasetView, sets: list[LabelSetRef]) -> CheckResult:
    """Gripper consistency over every stored chunk (see :mod:`validators.gripper`)."""
    c, space = view.columns, view.meta.action_space
    grip = GripperRange(open=float(space.gripper_open), closed=float(space.gripper_closed))
    bad, col = [], gripper_column(view)
    for s in sets:
        msg = gripper_failure(
            c[schema.RRS_CHUNK][s.row, s.slot],
            approach_steps=len(s.approach),
            holding=int(c[schema.HAND_STATE][s.row]) == 1,
            release=s.reference.action_type == "release",
            interaction_step=s.interaction_step,
            grip=grip,
            column=col,
        )
        if msg:
            bad.append(f"{s.label}: {msg}")
    return tally("label_sets.gripper", bad, len(sets), what="label sets")


def check_chunks(view: DatasetView, sets: list[LabelSetRef]) -> CheckResult:
    """Chunks = approach actions, then the recorded actions from the junction (gripper held)."""
    c, bad = view.columns, []
    for s in sets:
        chunk, pad = expected_chunk(commanded_actions(view, s), c[schema.RRS_CHUNK].shape[2])
        err = float(np.max(np.abs(chunk - c[schema.RRS_CHUNK][s.row, s.slot]), initial=0.0))
        if err > 1e-6 or np.any(pad != c[schema.RRS_CHUNK_PAD][s.row, s.slot]):
            bad.append(f"{s.label}: chunk differs by {err:.2e}")
    return tally("label_sets.chunks", bad, len(sets), what="label sets")


def expected_chunk(actions: NDArray[np.float64], size: int) -> tuple[NDArray[np.float64], ...]:
    """What a stored chunk must hold: the first ``size`` actions (size, A), the last one
    repeated past the end, and the pad flags (size,) that are 1 on the repeats."""
    n = len(actions)
    chunk = np.vstack([actions[:size], np.repeat(actions[-1:], max(0, size - n), axis=0)])
    return chunk, (np.arange(size) >= n).astype(np.float64)


def trajectory_of(view: DatasetView, s: LabelSetRef) -> LabelSetTrajectory:
    """The synthesised motion of one label set."""
    ee = view.columns[schema.EE_POSE][view.episode_rows(s.episode)].astype(np.float64)
    ref = s.reference
    return LabelSetTrajectory(
        s.label,
        ee[s.frame],
        s.approach,
        ee[ref.start : ref.end + 1, :3],
        s.junction_frame - ref.start,
        ee[ref.interaction_frame, :3],
        s.method,
    )


def check_trajectories(
    view: DatasetView, sets: list[LabelSetRef], tol: TrajectoryTolerances
) -> list[CheckResult]:
    """The trajectory checks, one result per check over all label sets."""
    outcomes = (check_trajectory(trajectory_of(view, s), tol, view.meta.action_space)
                for s in sets)  # fmt: skip
    return tally_per_check("trajectory", outcomes, CHECKS, what="label sets",
                           lower_is_worse=("min_distance",))  # fmt: skip
