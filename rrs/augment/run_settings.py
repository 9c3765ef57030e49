"""The resolved settings of one augment run: what every episode worker needs to know.

:class:`AugmentSettings` is one picklable, frozen object, built once in the main process by
:func:`build_settings` from the user's :class:`~rrs.augment.config.AugmentConfig` and *all*
episodes of the source (the timing limits are a high percentile of every episode's speeds
and accelerations: a single demo's are often too tight; the workspace is the demos' box; the
junction radius d_max is the workspace scale, the diagonal of that box,
:func:`workspace_d_max`; joint-absolute datasets add the joint limits), so every worker
count and every shard uses the same numbers.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.rain_meta import ActionSpace
from rrs.augment.config import AugmentConfig
from rrs.augment.inputs import EpisodeData
from rrs.augment.joint_space import JointSpace, joint_limits
from rrs.augment.workspace import Workspace
from rrs.core.candidate_types import CandidateRules
from rrs.core.limits import cartesian_limits_from_demos
from rrs.core.retarget_types import RETARGET_PRESETS, RetargetConfig
from validators.joint_trajectory import JointTolerances
from validators.trajectory import TrajectoryTolerances


@dataclass(frozen=True)
class AugmentSettings:
    """Per-run settings shared by all episode workers.

    Attributes:
        slots: K, label sets per frame.
        seed: Seed of the per-frame candidate order.
        retarget: Retarget options with the limits filled in.
        rules: Candidate rules.
        space: The dataset's action space.
        action_types: Action-type vocabulary.
        objects: Object name -> instance id.
        fps: Dataset rate, Hz.
        chunk: H.
        plan: N.
        alpha: S_dist rate, 1/m.
        workspace: The box approaches must stay in.
        checks: Tolerances of the trajectory checks every label set must pass.
        joint: The joint layout of a joint-absolute dataset (None: EE-delta).
        joint_checks: Tolerances of the joint checks (joint-absolute only).
    """

    slots: int
    seed: int
    retarget: RetargetConfig
    rules: CandidateRules
    space: ActionSpace
    action_types: tuple[str, ...]
    objects: dict[str, int]
    fps: float
    chunk: int
    plan: int
    alpha: float
    workspace: Workspace
    checks: TrajectoryTolerances
    joint: JointSpace | None = None
    joint_checks: JointTolerances | None = None

    def object_id(self, name: str) -> int:
        """Instance id of an object name (0 when unknown or empty)."""
        return int(self.objects.get(name, 0))


def workspace_d_max(ee: list[NDArray[np.float64]]) -> float:
    """d_max of Eq. 7 from the data: the diagonal of the EE box of every episode, m."""
    return Workspace.from_positions(np.concatenate(ee), 0.0).diagonal


def build_settings(
    cfg: AugmentConfig,
    meta: Any,
    episodes: list[EpisodeData],
    fps: float,
    joint: JointSpace | None = None,
) -> AugmentSettings:
    """Settings from the config and every episode of the source (``joint``: joint-absolute)."""
    ee = [e.ee[:, :3] for e in episodes]
    limits = cfg.limits or cartesian_limits_from_demos(ee, fps, percentile=cfg.percentile)
    workspace = cfg.workspace or Workspace.from_positions(np.concatenate(ee), cfg.workspace_margin)
    params = meta.label_params
    d_max = cfg.d_max or workspace_d_max(ee)
    retarget = dataclasses.replace(RETARGET_PRESETS[cfg.method], limits=limits, d_max=d_max)
    retarget = dataclasses.replace(
        retarget, timing=dataclasses.replace(retarget.timing, solver=cfg.timing_solver))
    joint_checks = None
    if joint is not None:
        qs = [joint.actions_to_rad(e.actions)[:, :-1] for e in episodes]  # the commands
        va, joint_checks = joint_limits(joint, qs, fps, percentile=cfg.percentile)
        retarget = dataclasses.replace(retarget, joint_limits=va)
    checks = TrajectoryTolerances(
        speed=limits.speed,
        acceleration=limits.acceleration,
        fps=fps,
        workspace_lo=np.asarray(workspace.lo),
        workspace_hi=np.asarray(workspace.hi),
        theta_max=retarget.theta_max,
        tangent=float(np.radians(cfg.tangent_deg)),
        min_distance=cfg.rules.min_distance,
    )
    return AugmentSettings(
        slots=cfg.max_candidates,
        seed=cfg.seed,
        retarget=retarget,
        rules=cfg.rules,
        space=meta.action_space,
        action_types=tuple(meta.action_types),
        objects={name: oid for oid, name in meta.objects.items()},
        fps=fps,
        chunk=int(params.get("H", schema.CHUNK_SIZE)),
        plan=int(params.get("N", schema.PLAN_POINTS)),
        alpha=float(params.get("alpha", 10.0)),
        workspace=workspace,
        checks=checks,
        joint=joint,
        joint_checks=joint_checks,
    )
