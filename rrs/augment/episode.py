"""The per-episode worker: every frame's K retarget label sets and its candidate report.

At each frame t the rules decide on every subtask row; the accepted rows are tried in a
seeded random order (``default_rng([seed, episode, t])``, so the result does not depend on
the worker count or the shard) until K label sets are synthesised: junction, approach,
TOPP-RA timing, action conversion (:func:`rrs.core.retarget.retarget_ee`), then the stored label
set must pass the trajectory checks of :mod:`validators.trajectory` (limits at the dataset
rate across the junction, continuity, no saturation, workspace, 3 cm). A joint-absolute
dataset takes :func:`rrs.augment.joint_label_set.try_joint` instead (IK, joint TOPP-RA,
the checks of :mod:`validators.joint_trajectory`). Whatever is left when the
slots are full is reported as ``slots_full``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.candidate_report import CHECK_REASONS, CandidateRows, StageReason
from dataset_tools.mask_stats import object_overlaps, pixel_counts
from rrs.augment import features as F
from rrs.augment.frame_candidates import frame_decisions, interaction_points
from rrs.augment.inputs import EpisodeData
from rrs.augment.joint_label_set import joint_references, try_joint
from rrs.augment.label_set import LabelSet, approach_state, build_label_set, reference_of
from rrs.augment.run_settings import AugmentSettings
from rrs.core.candidate_types import CandidateDecision
from rrs.core.errors import ConfigError
from rrs.core.retarget import retarget_ee
from validators.trajectory import LabelSetTrajectory, check_trajectory


@dataclass
class EpisodeResult:
    """What a worker returns for one episode.

    Attributes:
        episode: Episode index.
        labels: ``label.rrs.*`` name -> values (T, *logical shape).
        rows: Its candidate report rows.
    """

    episode: int
    labels: dict[str, NDArray[Any]]
    rows: CandidateRows


def _put(labels: dict[str, NDArray[Any]], t: int, k: int, ls: LabelSet) -> None:
    values = {
        F.VALID: 1.0,
        F.ACTION_TYPE: ls.action_type,
        F.TARGET_ID: ls.target_id,
        F.REFERENCE: ls.reference_subtask,
        F.CHUNK: ls.chunk,
        F.CHUNK_PAD: ls.chunk_pad,
        F.PLAN: ls.plan,
        F.DISTANCE: ls.distance,
        F.ALIGNMENT: ls.alignment,
        F.JUNCTION_FRAME: ls.junction_frame,
        F.JUNCTION_SCORE: ls.junction_score,
        F.METHOD: ls.method,
    }
    for name, v in values.items():
        labels[name][t, k] = v


def _try(
    ep: EpisodeData, t: int, d: CandidateDecision, settings: AugmentSettings, refs: dict[int, Any]
) -> tuple[LabelSet | None, str, str]:
    """Synthesise one candidate: (label set, "", "") or (None, reason, message)."""
    s = next(r for r in ep.subtasks if r.index == d.subtask_index)
    if settings.joint is not None:
        return try_joint(ep, t, s, settings, refs)
    res = retarget_ee(
        refs[s.index],
        approach_state(ep, t, settings),
        space=settings.space,
        config=settings.retarget,
    )
    if not res.ok:
        return None, res.status.value, res.reason
    ls = build_label_set(ep, t, s, res, settings)
    traj = LabelSetTrajectory(
        label=f"frame {t}",
        start_pose=ep.ee[t],
        approach_actions=ls.approach_actions.astype(np.float64),
        reference_positions=ep.ee[s.start : s.end + 1, :3],
        junction_index=res.junction.index,
        interaction_point=ep.ee[s.interaction_frame, :3],
        method=res.method.value,
    )
    for check, (_, msg) in check_trajectory(traj, settings.checks, settings.space).items():
        if msg:
            return None, CHECK_REASONS[check], msg
    return ls, "", ""


def augment_episode(ep: EpisodeData, settings: AugmentSettings) -> EpisodeResult:
    """All label sets and report rows of one episode."""
    if settings.space.kind not in ("ee_delta", "joint_absolute"):
        raise ConfigError(
            f"rrs augment supports ee_delta and joint_absolute action spaces; this "
            f"dataset's is {settings.space.kind!r}"
        )
    where = f"episode {ep.episode}"
    counts = pixel_counts(ep.segmentation, where=where)
    overlaps = None
    if ep.object_masks:  # each object's own mask: a target behind the held object is seen
        ids = {s.target_id for s in ep.subtasks} | {
            settings.object_id(s.held_object) for s in ep.subtasks if s.held_object
        }
        overlaps = object_overlaps(ep.object_masks, ids, where=where)
    points = interaction_points(ep)
    if settings.joint is not None:
        refs: dict[int, Any] = joint_references(ep, settings.joint, settings.fps)
    else:
        refs = {s.index: reference_of(ep, s, settings.fps) for s in ep.subtasks}
    feats = F.augment_features(
        ep.actions.shape[1], settings.slots, chunk=settings.chunk, plan=settings.plan
    )
    labels = F.empty_slots(ep.length, feats)
    rows = CandidateRows()
    for t in range(ep.length):
        decisions, _ = frame_decisions(ep, t, counts[t], points, settings, overlaps=overlaps)
        for d in decisions:
            if not d.accepted:
                rows.add(
                    ep.episode, t, d, reason=d.reason.value if d.reason else "", message=d.message
                )
        open_ = [d for d in decisions if d.accepted]
        rng = np.random.default_rng([settings.seed, ep.episode, t])
        filled = 0
        for i in rng.permutation(len(open_)):
            d = open_[int(i)]
            if filled == settings.slots:
                rows.add(
                    ep.episode,
                    t,
                    d,
                    reason=StageReason.SLOTS_FULL.value,
                    message=f"{settings.slots} slots taken",
                )
                continue
            ls, reason, msg = _try(ep, t, d, settings, refs)
            if ls is None:
                rows.add(ep.episode, t, d, reason=reason, message=msg)
                continue
            _put(labels, t, filled, ls)
            rows.add(
                ep.episode,
                t,
                d,
                slot=filled,
                junction_frame=ls.junction_frame,
                junction_score=ls.junction_score,
                approach=ls.approach_actions,
            )
            filled += 1
    return EpisodeResult(ep.episode, labels, rows)
