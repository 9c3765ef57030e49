"""Label checks: no NaN, value ranges, completion monotone, plan endpoints, target masks.

- ``labels.finite``: every numeric label is finite;
- ``labels.ranges``: completion in {0, 1}; S_dist, S_align in [0, 1]; hand state in
  {0, 1}; action types in the vocabulary; target ids among the objects; unit quaternions;
  pad flags in {0, 1}; in the label sets: valid in {0, 1}, and for valid slots the same
  ranges plus a known approach method; every field of an empty slot holds ``EMPTY_SLOT``;
- ``labels.completion``: y_t never decreases within a subtask;
- ``labels.subtask_table``: ``label.subtask``, ``label.action_type`` and ``label.target_id``
  of every frame agree with its row of the subtask table;
- ``labels.plan_endpoints``: the last plan waypoint is the subtask's interaction point
  (the reference's for a label set);
- ``labels.masks``: the target mask of every valid label set is non-empty at its frame
  (fail); frames whose own target is invisible in every view are counted (warning).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.mask_stats import pixel_counts
from validators.loading import DatasetView
from validators.report import CheckResult, tally

_UNIT = {schema.COMPLETION: (0, 1), schema.DISTANCE: (0, 1), schema.ALIGNMENT: (0, 1)}


def check_finite(view: DatasetView) -> CheckResult:
    """No NaN or inf in any numeric label."""
    bad = []
    names = [k for k in view.columns if k.startswith(schema.PREFIX)]
    for k in names:
        v = np.asarray(view.columns[k], dtype=float)
        rows = np.flatnonzero(~np.isfinite(v.reshape(len(v), -1)).all(axis=1))
        if rows.size:
            bad.append(f"{k}: {rows.size} rows (first {int(rows[0])})")
    return tally("labels.finite", bad, len(names), what="label features")


def _outside(v: NDArray[Any], lo: float, hi: float) -> int:
    return int(np.sum((v < lo - 1e-6) | (v > hi + 1e-6)))


def check_ranges(view: DatasetView) -> CheckResult:
    """Values inside their ranges (see the module docstring)."""
    c, bad = view.columns, []
    n_types = len(view.meta.action_types)
    ids = np.array([0, *view.meta.objects])
    for k, (lo, hi) in _UNIT.items():
        bad += [f"{k}: {n} values outside [{lo}, {hi}]" for n in [_outside(c[k], lo, hi)] if n]
    if np.any(~np.isin(c[schema.COMPLETION], [0.0, 1.0])):
        bad.append("label.completion not in {0, 1}")
    if np.any(~np.isin(c[schema.HAND_STATE], [0, 1])):
        bad.append("label.hand_state not in {0, 1}")
    if _outside(c[schema.ACTION_TYPE], 0, n_types - 1):
        bad.append(f"label.action_type outside 0..{n_types - 1}")
    if np.any(~np.isin(c[schema.TARGET_ID], ids)):
        bad.append(f"label.target_id not among the object ids {ids.tolist()}")
    norm = np.linalg.norm(c[schema.EE_POSE][:, 3:], axis=1)
    if np.any(np.abs(norm - 1) > 1e-3):
        bad.append(f"label.ee_pose quaternion norm off by {np.max(np.abs(norm - 1)):.2e}")
    if np.any(~np.isin(c[schema.ACTION_CHUNK_PAD], [0.0, 1.0])):
        bad.append("label.action_chunk_pad not in {0, 1}")
    if view.has_rrs:
        bad += _rrs_ranges(c, n_types, ids)
    return tally("labels.ranges", bad, len(c[schema.COMPLETION]), what="frames")


def _rrs_ranges(c: dict[str, NDArray[Any]], n_types: int, ids: NDArray[Any]) -> list[str]:
    valid = c[schema.RRS_VALID]
    if np.any(~np.isin(valid, [0.0, 1.0])):
        return ["label.rrs.valid not in {0, 1}"]
    on = valid > 0.5
    bad = [
        f"{k} outside [0, 1] in valid slots"
        for k in (schema.RRS_DISTANCE, schema.RRS_ALIGNMENT)
        if _outside(c[k][on], 0, 1)
    ]
    if _outside(c[schema.RRS_ACTION_TYPE][on], 0, n_types - 1):
        bad.append("label.rrs.action_type outside the vocabulary in valid slots")
    if np.any(~np.isin(c[schema.RRS_TARGET_ID][on], ids[ids > 0])):
        bad.append("label.rrs.target_id of a valid slot is not an object id")
    if np.any(~np.isin(c[schema.RRS_METHOD][on], list(schema.APPROACH_METHOD_CODES.values()))):
        bad.append("label.rrs.approach_method unknown in valid slots")
    for k in c:
        if k.startswith(schema.RRS_PREFIX) and k != schema.RRS_VALID and c[k].shape[:2] == on.shape:
            n = int(np.sum(c[k][~on] != schema.EMPTY_SLOT))
            if n:
                bad.append(f"{k}: {n} values of empty slots are not {schema.EMPTY_SLOT}")
    return bad


def check_completion(view: DatasetView) -> CheckResult:
    """Completion is non-decreasing within every subtask."""
    bad = []
    for ep in view.spans:
        rows = view.episode_rows(ep)
        y, sub = view.columns[schema.COMPLETION][rows], view.columns[schema.SUBTASK][rows]
        drop = np.flatnonzero((np.diff(y) < 0) & (sub[1:] == sub[:-1]))
        if drop.size:
            bad.append(f"episode {ep} frame {int(drop[0]) + 1}: completion decreases")
    return tally("labels.completion", bad, len(view.spans), what="episodes")


def check_subtask_frames(view: DatasetView) -> CheckResult:
    """The per-frame subtask, action type and target agree with the subtask table."""
    c, bad = view.columns, []
    for ep in view.spans:
        rows = view.episode_rows(ep)
        for s in view.meta.episode_subtasks(ep):
            f = np.arange(s.start, s.end + 1)
            want = (s.index, view.meta.action_types.index(s.action_type)
                    if s.action_type in view.meta.action_types else -2, s.target_id)  # fmt: skip
            keys = (schema.SUBTASK, schema.ACTION_TYPE, schema.TARGET_ID)
            for k, w in zip(keys, want, strict=True):
                got = np.asarray(c[k][rows]).reshape(-1)[f]
                if np.any(got != w):
                    t = int(f[np.flatnonzero(got != w)[0]])
                    bad.append(f"episode {ep} frame {t}: {k} {got[t - s.start]}, table {w}")
    return tally("labels.subtask_table", bad, len(view.spans), what="episodes")


def check_plan_endpoints(view: DatasetView, *, tol: float = 1e-4) -> CheckResult:
    """The last waypoint is the interaction point (the reference's for label sets)."""
    c, bad, n = view.columns, [], 0
    plan = c[schema.PLAN]
    for ep in view.spans:
        rows = view.episode_rows(ep)
        ee, sub = c[schema.EE_POSE][rows, :3], c[schema.SUBTASK][rows]
        goal = {s.index: ee[s.interaction_frame] for s in view.meta.episode_subtasks(ep)}
        want = np.stack([goal[int(i)] for i in sub])
        err = np.linalg.norm(plan[rows][:, -1] - want, axis=1)
        n += len(err)
        if np.any(err > tol):
            bad.append(f"episode {ep} frame {int(np.argmax(err))}: {1000 * err.max():.2f} mm")
        if view.has_rrs:
            valid, ref = c[schema.RRS_VALID][rows] > 0.5, c[schema.RRS_REFERENCE][rows]
            for t, k in zip(*np.nonzero(valid), strict=True):
                n += 1
                if int(ref[t, k]) not in goal:  # e.g. valid = 1 on an empty (-1) slot
                    bad.append(f"episode {ep} frame {t} slot {k}: valid, but its reference "
                               f"subtask {int(ref[t, k])} is not one of the episode's")  # fmt: skip
                    continue
                e = float(np.linalg.norm(c[schema.RRS_PLAN][rows][t, k, -1] - goal[int(ref[t, k])]))
                if e > tol:
                    bad.append(f"episode {ep} frame {t} slot {k}: {1000 * e:.2f} mm")
    return tally("labels.plan_endpoints", bad, n, what="plans")


def check_masks(view: DatasetView) -> list[CheckResult]:
    """Target masks of valid label sets non-empty; invisible own targets counted."""
    if not view.segmentation:
        return [tally("labels.masks", [], 0, what="frames with segmentation")]
    counts = pixel_counts(list(view.segmentation.values()), where=str(view.root))
    rows = np.arange(len(counts))
    own = view.columns[schema.TARGET_ID]
    hidden = np.flatnonzero((own > 0) & (counts[rows, own] == 0))
    out = [
        tally(
            "labels.masks_own_target",
            [f"{hidden.size} frames (first row {int(hidden[0]) if hidden.size else 0})"]
            if hidden.size
            else [],
            len(rows),
            what="frames",
            warn_only=True,
        )
    ]
    if view.has_rrs:
        valid = view.columns[schema.RRS_VALID] > 0.5
        t, k = np.nonzero(valid)
        tid = view.columns[schema.RRS_TARGET_ID][t, k]
        empty = np.flatnonzero(counts[t, tid] == 0)
        bad = [f"row {int(t[i])} slot {int(k[i])} target {int(tid[i])}" for i in empty]
        out.append(tally("labels.masks", bad, len(t), what="label sets"))
    return out


def check_labels(view: DatasetView) -> list[CheckResult]:
    """All label checks."""
    return [
        check_finite(view),
        check_ranges(view),
        check_completion(view),
        check_subtask_frames(view),
        check_plan_endpoints(view),
        *check_masks(view),
    ]
