"""``rrs augment``: a labelled dataset -> the same dataset plus K retarget label sets per frame.

1. check that SRC carries the labels (an unlabelled SRC is annotated first by the
   application layer, :func:`rrs.cli.augment.annotate_then_augment`, not here);
2. read the labels, the subtask table and the segmentation PNGs; derive the timing limits
   and the workspace from *all* episodes (unless given);
3. run :func:`rrs.augment.episode.augment_episode` per episode over worker processes,
   in episode order;
4. write DST (:func:`dataset_tools.label_output.write_with_labels`) with the report under
   ``meta/rain/``, or, for ``--shard I/N``, a shard directory (:mod:`rrs.augment.shards`).
   A full run (or merge) with 0 label sets writes nothing and raises
   :class:`~rrs.errors.EmptyOutputError` saying why in one line.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from dataset_tools.candidate_report import CandidateRows
from dataset_tools.columns import lerobot_info
from dataset_tools.engine import run_ordered
from dataset_tools.integrity import check_dataset
from dataset_tools.label_output import write_with_labels
from dataset_tools.lerobot_io import check_output_path
from dataset_tools.rain_meta import read_rain_meta
from dataset_tools.segmentation import segmentation_views
from rrs.augment import features as F
from rrs.augment.config import AugmentConfig
from rrs.augment.episode import EpisodeResult, augment_episode
from rrs.augment.inputs import REQUIRED_LABELS, EpisodeData, check_videos, has_labels, load_episodes
from rrs.augment.joint_space import joint_space_of
from rrs.augment.report_files import augmented_meta, report_writer, settings_record
from rrs.augment.run_settings import AugmentSettings, build_settings
from rrs.augment.shards import Block, read_shards, source_fingerprint, write_shard
from rrs.augment.summary import AugmentSummary
from rrs.errors import DatasetError, EmptyOutputError


def _collect(results: Iterator[EpisodeResult], eps: list[EpisodeData]) -> Block:
    labels: dict[str, list[Any]] = {}
    rows = CandidateRows()
    for res in results:
        for k, v in res.labels.items():
            labels.setdefault(k, []).append(v)
        rows.extend(res.rows)
    return Block([e.episode for e in eps], {k: np.concatenate(v) for k, v in labels.items()}, rows)


def augment(cfg: AugmentConfig, *, merge: list[Path] | None = None) -> AugmentSummary:
    """Run ``rrs augment``; with ``merge``, join those shard directories instead of computing.

    Returns:
        The summary (also what ``--json`` writes).
    """
    t0 = time.perf_counter()
    if not Path(cfg.src).is_dir():
        raise DatasetError(f"{cfg.src} does not exist or is not a directory")
    inputs = [Path(cfg.src), *(merge or ())]
    out = check_output_path(cfg.destination(), overwrite=cfg.overwrite, inputs=inputs)
    summary = AugmentSummary(
        src=str(cfg.src),
        out=str(out),
        method=cfg.method,
        slots=cfg.max_candidates,
        workers=cfg.workers,
        shard=f"{cfg.shard.index}/{cfg.shard.count}" if cfg.shard else "",
    )
    src = Path(cfg.src)
    if not has_labels(src):
        raise DatasetError(
            f"{src} has no labels ({', '.join(REQUIRED_LABELS)}): annotate it first "
            "(rrs annotate, or rrs augment, which annotates an unlabelled SRC)"
        )
    t1 = time.perf_counter()
    check_dataset(src)  # finite numbers, timestamps, videos, episode table
    info, meta = lerobot_info(src), read_rain_meta(src)
    views = segmentation_views(info["features"])
    if not views:
        raise DatasetError(
            f"{src}: no label.segmentation.<view> feature; the candidate rules need target masks"
        )
    check_videos(src, info)
    joint = joint_space_of(info, meta.robot) if meta.action_space.kind == "joint_absolute" else None
    episodes = load_episodes(src, meta, views, joints=joint)
    settings = build_settings(cfg, meta, episodes, float(info["fps"]), joint)
    record = settings_record(cfg, settings)
    summary.seconds["load"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    chosen = cfg.shard.select(episodes) if cfg.shard and merge is None else episodes
    if merge is not None:
        block = read_shards(
            merge,
            fingerprint=source_fingerprint(src),
            settings=record,
            episodes=[e.episode for e in episodes],
        )
    else:
        block = _run(chosen, settings, cfg)
    summary.seconds["augment"] = time.perf_counter() - t2
    summary.episodes = len(chosen)
    _check_finite(block, chosen)
    valid = block.labels[F.VALID]
    summary.count(block.rows, len(valid), int((valid.sum(axis=1) > 0).sum()))
    if summary.accepted == 0 and (cfg.shard is None or merge is not None):
        unnamed = all(s.target_id <= 0 for e in episodes for s in e.subtasks)
        raise EmptyOutputError(f"0 label sets written: {summary.empty_reason(unnamed=unnamed)}")
    t3 = time.perf_counter()
    if cfg.shard is not None and merge is None:
        write_shard(
            out,
            block,
            {
                "source": source_fingerprint(src),
                "settings": record,
                "shard": [cfg.shard.index, cfg.shard.count],
            },
            overwrite=cfg.overwrite,
            inputs=inputs,
        )
    else:
        _write(src, out, block, episodes, meta, settings, record, cfg, inputs)
    summary.seconds["write"] = time.perf_counter() - t3
    summary.seconds["total"] = time.perf_counter() - t0
    summary.finish()
    return summary


def _check_finite(block: Block, chosen: list[EpisodeData]) -> None:
    """Never write a non-finite number (the sentinel of an empty slot is -1, D2)."""
    starts = np.cumsum([0] + [e.length for e in chosen])
    for key, values in block.labels.items():
        v = np.asarray(values)
        if not np.issubdtype(v.dtype, np.floating):
            continue
        bad = ~np.isfinite(v.reshape(len(v), -1)).all(axis=1)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            i = int(np.searchsorted(starts, row, side="right")) - 1
            ep = chosen[i].episode if 0 <= i < len(chosen) else "?"
            raise DatasetError(
                f"augment produced a non-finite {key} at episode {ep} frame "
                f"{row - starts[max(i, 0)]}; nothing was written"
            )


def _run(chosen: list[EpisodeData], settings: AugmentSettings, cfg: AugmentConfig) -> Block:
    bar = tqdm(
        total=sum(e.length for e in chosen),
        desc=f"augment ({cfg.method})",
        unit="frame",
        disable=not cfg.progress,
    )
    done: Callable[[EpisodeResult], None] = lambda r: bar.update(len(r.labels[F.VALID]))  # noqa: E731
    try:
        return _collect(
            run_ordered(augment_episode, chosen, settings, engine=cfg.engine_spec(), on_done=done),
            chosen,
        )
    finally:
        bar.close()


def _write(
    src: Path,
    out: Path,
    block: Block,
    episodes: list[EpisodeData],
    meta: Any,
    settings: AugmentSettings,
    record: dict[str, Any],
    cfg: AugmentConfig,
    inputs: list[Path],
) -> None:
    feats = F.augment_features(
        episodes[0].actions.shape[1], settings.slots, chunk=settings.chunk, plan=settings.plan
    )
    spans = [(e.episode, e.row_start, e.row_start + e.length) for e in episodes]
    write_with_labels(
        src,
        out,
        features=feats,
        labels=block.labels,
        episodes=spans,
        meta=augmented_meta(meta, feats, record),
        extra=report_writer(block.rows, record),
        overwrite=cfg.overwrite,
        inputs=inputs,
    )
