"""Schema checks: features, shapes, dtypes, statistics and ``meta/rain`` against the contract.

- ``schema.features``: every label feature of the contract (:mod:`dataset_tools.schema`;
  with retarget label sets also :func:`dataset_tools.schema.rrs_label_features`) exists with
  its dtype and flattened size;
- ``schema.meta_rain``: logical shapes recorded for every flattened label and matching the
  stored size, label parameters (H, N, alpha; K with label sets), the candidate report;
- ``schema.subtasks``: each episode's subtask rows tile its frames, start <= interaction
  <= end, action types in the vocabulary, target ids among the objects;
- ``schema.stats``: ``meta/stats.json`` has statistics for every label feature (per-id
  coverage for segmentation maps, never per pixel);
- ``schema.lerobot``: lerobot 0.4.4 opens the dataset and reads a frame.
"""

from __future__ import annotations

import json

import numpy as np

from dataset_tools import schema
from dataset_tools.lerobot_io import open_dataset
from rrs.core.errors import RainError
from validators.loading import DatasetView
from validators.report import CheckResult, CheckStatus, tally


def is_annotated(view: DatasetView) -> bool:
    """Whether the dataset carries any per-frame label of ``rrs annotate`` (else: a source)."""
    names = {f.name for f in schema.frame_label_features(1)}
    return any(k in names for k in view.info.features)


def _expected(view: DatasetView) -> list[schema.LabelFeature]:
    if not is_annotated(view):  # a source (demo, import, recording): nothing to expect yet
        return []
    a = view.info.features[schema.ACTION].shape[0]
    p = view.meta.label_params
    h, n = int(p.get("H", schema.CHUNK_SIZE)), int(p.get("N", schema.PLAN_POINTS))
    feats = list(schema.frame_label_features(a, chunk=h, plan=n))
    if view.has_rrs:
        feats += schema.rrs_label_features(a, int(p.get("K", 0)) or 1, chunk=h, plan=n)
    return feats


def check_features(view: DatasetView) -> CheckResult:
    """Every contract feature exists with its dtype and flattened size."""
    have = view.info.features
    bad = []
    for f in _expected(view):
        got = have.get(f.name)
        if got is None:
            bad.append(f"{f.name} missing")
        elif got.dtype != f.dtype or got.size != f.size:
            bad.append(f"{f.name}: {got.dtype} {list(got.shape)}, expected {f.dtype} ({f.size},)")
    for k, got in have.items():
        if schema.is_id_map(k) and got.dtype not in ("uint8", "uint16"):
            bad.append(f"{k}: {got.dtype}, expected a flat uint8/uint16 id map (not an image)")
    views = [k for k in have if k.startswith(schema.IMAGE_PREFIX)]
    if not views:
        bad.append("no camera observation.images.<view>")
    return tally("schema.features", bad, len(_expected(view)), what="features")


def check_meta_rain(view: DatasetView) -> CheckResult:
    """Logical shapes, label parameters and the report in ``meta/rain``."""
    bad = []
    for k, f in view.info.features.items():
        if not k.startswith(schema.PREFIX) or k == schema.SIM_STATE:
            continue
        shape = view.meta.shapes.get(k)
        if shape is None:
            bad.append(f"no logical shape for {k}")
        elif int(np.prod(shape)) != f.size:
            bad.append(f"{k}: logical {shape} != stored {list(f.shape)}")
    need = (["H", "N", "alpha"] if is_annotated(view) else []) + (["K"] if view.has_rrs else [])
    bad += [f"label_params.{k} missing" for k in need if k not in view.meta.label_params]
    if view.has_rrs and (view.report is None or view.report_doc is None):
        bad.append("label.rrs.* present but the candidate report is missing from meta/rain")
    if not view.meta.action_types:
        bad.append("empty action-type vocabulary")
    return tally("schema.meta_rain", bad, len(view.info.features), what="entries")


def check_subtasks(view: DatasetView) -> CheckResult:
    """Each episode's subtask table tiles its frames with consistent rows."""
    bad = []
    for ep, (a, b) in view.spans.items():
        rows = view.meta.episode_subtasks(ep)
        if not rows and not is_annotated(view) and not view.meta.subtasks:
            continue  # a source without a subtask table: rrs annotate segments it
        if not rows:
            bad.append(f"episode {ep}: no subtasks")
            continue
        expect = 0
        for s in rows:
            if s.start != expect or not s.start <= s.interaction_frame <= s.end:
                bad.append(
                    f"episode {ep} subtask {s.index}: start {s.start} (expected {expect}),"
                    f" interaction {s.interaction_frame}, end {s.end}"
                )
            if s.action_type not in view.meta.action_types:
                bad.append(f"episode {ep} subtask {s.index}: unknown action {s.action_type!r}")
            if s.target_id and s.target_id not in view.meta.objects:
                bad.append(f"episode {ep} subtask {s.index}: target id {s.target_id} unknown")
            expect = s.end + 1
        if expect != b - a:
            bad.append(f"episode {ep}: subtasks end at {expect - 1}, episode at {b - a - 1}")
    return tally("schema.subtasks", bad, len(view.spans), what="episodes")


def check_stats(view: DatasetView) -> CheckResult:
    """``meta/stats.json`` covers every label feature."""
    path = view.root / "meta" / "stats.json"
    stats = json.loads(path.read_text()) if path.is_file() else {}
    names = [k for k in view.info.features if k.startswith(schema.PREFIX)]
    bad = [f"{k} has no statistics" for k in names if k not in stats]
    for k in names:
        size = {"uint8": schema.SEGMENTATION_IDS, "uint16": schema.OBJECT_MASK_BITS}
        want = size.get(view.info.features[k].dtype) if schema.is_id_map(k) else None
        got = len(stats.get(k, {}).get("mean", [])) if want else want
        if want and got != want:
            bad.append(f"{k}: {got} statistics per key, expected {want} per-id coverages")
    return tally("schema.stats", bad, len(names), what="label features")


def check_lerobot(view: DatasetView) -> CheckResult:
    """lerobot opens the dataset and reads its first frame."""
    try:
        ds = open_dataset(view.root)
        item = ds[0]
    except (RainError, OSError, ValueError, KeyError, RuntimeError) as exc:
        return CheckResult(
            "schema.lerobot", CheckStatus.FAIL, f"lerobot cannot load it: {exc}", 1, 1
        )
    return CheckResult(
        "schema.lerobot",
        CheckStatus.PASS,
        f"lerobot loads {ds.num_episodes} episodes, {ds.num_frames} frames "
        f"({len(item)} keys per frame)",
        1,
        0,
    )


def check_schema(view: DatasetView, *, lerobot: bool = True) -> list[CheckResult]:
    """All schema checks."""
    out = [check_features(view), check_meta_rain(view), check_subtasks(view), check_stats(view)]
    return out + ([check_lerobot(view)] if lerobot else [])
