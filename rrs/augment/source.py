"""The settings of an augment run, from the config and all episodes of the source.

:func:`build_settings` derives the timing limits (a high percentile of the
speeds and accelerations of *every* episode: a single demo's are often too tight) and the
workspace from all episodes, so every worker count and every shard uses the same numbers.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from dataset_tools import schema
from rrs.augment.config import AugmentConfig
from rrs.augment.inputs import EpisodeData
from rrs.augment.settings import AugmentSettings, Workspace
from rrs.limits import cartesian_limits_from_demos
from rrs.retarget_types import RETARGET_PRESETS
from validators.trajectory import TrajectoryTolerances


def build_settings(
    cfg: AugmentConfig, meta: Any, episodes: list[EpisodeData], fps: float
) -> AugmentSettings:
    """Settings from the config and every episode of the source."""
    ee = [e.ee[:, :3] for e in episodes]
    limits = cfg.limits or cartesian_limits_from_demos(ee, fps, percentile=cfg.percentile)
    workspace = cfg.workspace or Workspace.from_positions(np.concatenate(ee), cfg.workspace_margin)
    params = meta.label_params
    retarget = dataclasses.replace(RETARGET_PRESETS[cfg.method], limits=limits)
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
    )
