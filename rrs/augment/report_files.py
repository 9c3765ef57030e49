"""What ``rrs augment`` records under ``meta/rain/``.

- ``info.json``: the logical shapes of the ``label.rrs.*`` features, ``label_params.K``
  and ``extra.rrs_augment`` (the settings record);
- ``rrs_report.json``: the settings record (method, K, seed, limits and where they came
  from, workspace, junction and rule parameters) and the candidate counts per episode (an
  episode table, re-indexed by ``rrs split``/``merge``; :func:`report_totals` sums it);
- ``rrs_candidates.json``: every candidate (:mod:`dataset_tools.candidate_report`).

Nothing here depends on the worker count or the wall time, so the files are
byte-identical for any ``--workers``.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools.candidate_report import REPORT_FILE, SUMMARY_FILE, CandidateRows, ReportFile
from dataset_tools.rain_meta import RainMeta
from dataset_tools.schema import LabelFeature, logical_shapes
from rrs.augment.config import AugmentConfig
from rrs.augment.features import METHOD_CODES
from rrs.augment.run_settings import AugmentSettings
from rrs.core.errors import ConfigError

REPORT_VERSION = 1


def settings_record(cfg: AugmentConfig, s: AugmentSettings) -> dict[str, Any]:
    """JSON-ready record of the settings that determine the labels."""
    r = s.retarget
    lim = r.limits
    if lim is None:
        raise ConfigError("settings_record needs settings with the limits filled in")
    rules = s.rules
    record: dict[str, Any] = {
        "method": cfg.method,
        "method_code": METHOD_CODES[cfg.method],
        "K": s.slots,
        "seed": s.seed,
        "fps": s.fps,
        "H": s.chunk,
        "N": s.plan,
        "alpha": s.alpha,
        "limits": {
            "speed": lim.speed,
            "acceleration": lim.acceleration,
            "source": "explicit" if cfg.limits else f"p{cfg.percentile:g} of all episodes",
            "units": "m/s, m/s^2",
        },
        "workspace": {
            "lo": list(s.workspace.lo),
            "hi": list(s.workspace.hi),
            "source": "explicit"
            if cfg.workspace
            else f"EE box of all episodes + {cfg.workspace_margin:g} m",
        },
        "junction": {
            "d_max": r.d_max,
            "d_max_source": "explicit" if cfg.d_max else "diagonal of the EE box of all episodes",
            "theta_max": r.theta_max,
            "n_steps": r.n_steps,
        },
        "checks": {
            "tangent_deg": float(np.degrees(s.checks.tangent)),
            "position": s.checks.position,
            "relative": s.checks.relative,
            "min_step": s.checks.min_step,
        },
        "rules": {
            "empty_actions": sorted(rules.empty_actions),
            "holding_actions": sorted(rules.holding_actions),
            "max_overlap": rules.max_overlap,
            "min_mask_pixels": rules.min_mask_pixels,
            "min_distance": rules.min_distance,
        },
    }
    if s.joint_checks is not None:
        jc = s.joint_checks
        record["joint_limits"] = {
            "velocity": [float(v) for v in jc.velocity],
            "acceleration": [float(a) for a in jc.acceleration],
            "source": f"velocity: the URDF; acceleration: p{cfg.percentile:g} of all episodes",
            "units": "rad/s, rad/s^2 (URDF joints, arm order of the robot entry)",
            "joint_gap": jc.joint_gap,
            "ik_residual": jc.ik_residual,
            "reach": jc.reach,
            "tangent_blend_m": r.joint_blend,
        }
    return record


def augmented_meta(
    meta: RainMeta, features: tuple[LabelFeature, ...], record: dict[str, Any]
) -> RainMeta:
    """DST's ``meta/rain`` info: SRC's plus shapes, K and the settings record."""
    return dataclasses.replace(
        meta,
        shapes={**meta.shapes, **logical_shapes(features)},
        label_params={**meta.label_params, "K": record["K"]},
        extra={
            **meta.extra,
            "rrs_augment": {**record, "report": SUMMARY_FILE, "candidates": REPORT_FILE},
        },
    )


def episode_counts(episode: int, rows: CandidateRows) -> dict[str, Any]:
    """One episode's entry of ``rrs_report.json``."""
    return {
        "episode": episode,
        "candidates": len(rows),
        "accepted": int(sum(rows.cols["accepted"])),
        "rejected_by_reason": dict(sorted(rows.reasons().items())),
        "accepted_by_action_type": dict(sorted(rows.accepted_by("action_type").items())),
    }


def report_document(episodes: list[dict[str, Any]], record: dict[str, Any]) -> dict[str, Any]:
    """The content of ``rrs_report.json``: settings and the per-episode counts."""
    return {
        "version": REPORT_VERSION,
        "settings": record,
        "episodes": sorted(episodes, key=lambda e: int(e["episode"])),
        "candidates_file": REPORT_FILE,
    }


def report_totals(doc: dict[str, Any]) -> dict[str, Any]:
    """Dataset totals of a ``rrs_report.json`` (sums of its per-episode counts)."""
    out: dict[str, Any] = {
        "candidates": 0,
        "accepted": 0,
        "rejected_by_reason": {},
        "accepted_by_action_type": {},
    }
    for ep in doc.get("episodes", []):
        out["candidates"] += ep["candidates"]
        out["accepted"] += ep["accepted"]
        for key in ("rejected_by_reason", "accepted_by_action_type"):
            for k, n in ep[key].items():
                out[key][k] = out[key].get(k, 0) + n
    return out


class ReportStream:
    """``rrs_candidates.json`` and ``rrs_report.json`` of a ``meta/rain`` directory, streamed.

    Args:
        rain_dir: The output's ``meta/rain`` directory.
        record: The settings record.
    """

    def __init__(self, rain_dir: Path, record: dict[str, Any]) -> None:
        rain_dir.mkdir(parents=True, exist_ok=True)
        self._dir, self._record = rain_dir, record
        self._file = ReportFile(rain_dir / REPORT_FILE)
        self._episodes: list[dict[str, Any]] = []

    def add(self, rows: CandidateRows) -> None:
        """The next episodes' rows, in data order."""
        self._file.add(rows)
        self._episodes += [episode_counts(e, r) for e, r in rows.by_episode().items()]

    def close(self) -> None:
        """End the candidates file; write the report."""
        self._file.close()
        doc = report_document(self._episodes, self._record)
        (self._dir / SUMMARY_FILE).write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
