"""The source of an augment run: annotated first when unlabelled; settings from all episodes.

:func:`labelled_source` yields SRC itself when it carries the labels augment reads, else
annotates it with :func:`annotators.annotate.annotate` (the code behind ``rrs annotate``,
with the ``--registry`` given to augment) into a temporary sibling of DST that is removed
afterwards. :func:`build_settings` derives the timing limits (a high percentile of the
speeds and accelerations of *every* episode: a single demo's are often too tight) and the
workspace from all episodes, so every worker count and every shard uses the same numbers.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools import schema
from rrs.augment.config import AugmentConfig
from rrs.augment.inputs import EpisodeData, has_labels
from rrs.augment.settings import AugmentSettings, Workspace
from rrs.augment.summary import AugmentSummary
from rrs.errors import ConfigError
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


@contextmanager
def labelled_source(cfg: AugmentConfig, out: Path, summary: AugmentSummary) -> Iterator[Path]:
    """SRC itself when labelled, else SRC annotated into a temporary sibling of DST."""
    if has_labels(cfg.src):
        yield Path(cfg.src)
        return
    if cfg.shard is not None:
        raise ConfigError(
            f"{cfg.src} has no labels: annotate it once with rrs annotate before "
            "sharding, so every shard reads the same labels"
        )
    from annotators.annotate import AnnotateConfig, annotate

    tmp = out.with_name(f".{out.name}.annotate-{os.getpid()}")
    t0 = time.perf_counter()
    try:
        annotate(
            AnnotateConfig(
                src=Path(cfg.src),
                out=tmp,
                registry=cfg.registry,
                overwrite=True,
                progress=cfg.progress,
            )
        )
        summary.annotated = True
        summary.seconds["annotate"] = time.perf_counter() - t0
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
