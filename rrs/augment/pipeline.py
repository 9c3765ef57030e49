"""``rrs augment``: a labelled dataset -> the same dataset plus K retarget label sets per frame.

1. check that SRC carries the labels (an unlabelled SRC is annotated first by the
   application layer, :func:`rrs.cli.augment.annotate_then_augment`, not here);
2. read the small per-frame labels and the subtask table of every episode; derive the
   timing limits and the workspace from *all* episodes (unless given);
3. stream the episodes, each with its segmentation maps, through
   :func:`rrs.augment.episode.augment_episode` on the engine (worker processes or Ray), the
   results back in episode order;
4. write each result into DST as it arrives (:func:`dataset_tools.label_output.labelled_output`:
   label columns data file by data file, per-episode statistics; the candidate report
   under ``meta/rain/``, :class:`rrs.augment.report_files.ReportStream`), so memory does not
   grow with the dataset; or, for ``--shard I/N``, a shard directory (:mod:`rrs.augment.shards`).
   A full run (or merge) with 0 label sets writes nothing and raises
   :class:`~rrs.core.errors.EmptyOutputError` saying why in one line.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from dataset_tools.candidate_report import CandidateRows
from dataset_tools.engine import run_ordered
from dataset_tools.integrity import check_dataset
from dataset_tools.label_output import labelled_output
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import check_output_path
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta, write_rain_meta
from dataset_tools.segmentation import segmentation_views
from rrs.augment import features as F
from rrs.augment.config import AugmentConfig
from rrs.augment.episode import EpisodeResult, augment_episode
from rrs.augment.inputs import (
    REQUIRED_LABELS,
    EpisodeData,
    has_labels,
    load_episodes,
    missing_labels,
    with_maps,
)
from rrs.augment.joint_space import joint_space_of
from rrs.augment.report_files import ReportStream, augmented_meta, settings_record
from rrs.augment.run_settings import AugmentSettings, build_settings
from rrs.augment.shards import Block, read_shards, source_fingerprint, write_shard
from rrs.augment.summary import AugmentSummary
from rrs.core.errors import DatasetError, EmptyOutputError


def _collect(results: Iterator[EpisodeResult], eps: list[EpisodeData]) -> Block:
    labels: dict[str, list[Any]] = {}
    rows = CandidateRows()
    for res in results:
        for k, v in res.labels.items():
            labels.setdefault(k, []).append(v)
        rows.extend(res.rows)
    return Block([e.episode for e in eps], {k: np.concatenate(v) for k, v in labels.items()}, rows)


def _block_results(block: Block, chosen: list[EpisodeData]) -> Iterator[EpisodeResult]:
    """A merged block as per-episode results (in ``chosen`` order, which is the block's)."""
    rows = block.rows.by_episode()
    row = 0
    for ep in chosen:
        labels = {k: v[row : row + ep.length] for k, v in block.labels.items()}
        row += ep.length
        yield EpisodeResult(ep.episode, labels, rows.get(ep.episode, CandidateRows()))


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
    if missing := missing_labels(src):
        raise DatasetError(
            f"{src}/meta/info.json: a labelled dataset without {', '.join(missing)}, so the "
            "output would lack it: annotate the source again (rrs annotate SRC --out DIR), or "
            "pass rrs augment the unlabelled recording"
        )
    t1 = time.perf_counter()
    check_dataset(src)  # finite numbers, timestamps, videos, episode table
    info, meta = read_lerobot_info(src), read_rain_meta(src)
    views = segmentation_views(info.features)
    if not views:
        raise DatasetError(
            f"{src}: no label.segmentation.<view> feature; the candidate rules need target masks"
        )
    joint = joint_space_of(info, meta.robot) if meta.action_space.kind == "joint_absolute" else None
    episodes = load_episodes(src, meta, views, joints=joint)
    settings = build_settings(cfg, meta, episodes, info.fps, joint)
    record = settings_record(cfg, settings)
    summary.seconds["load"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    chosen = cfg.shard.select(episodes) if cfg.shard and merge is None else episodes
    summary.episodes = len(chosen)
    if merge is not None:
        block = read_shards(
            merge,
            fingerprint=source_fingerprint(src),
            settings=record,
            episodes=[e.episode for e in episodes],
        )
        results: Iterator[EpisodeResult] = _block_results(block, chosen)
    else:
        wanted = {e.episode for e in chosen}
        jobs = (e for e in with_maps(src, episodes, views) if e.episode in wanted)
        results = _run(jobs, sum(e.length for e in chosen), settings, cfg)
    checked = (_counted(r, summary) for r in results)
    if cfg.shard is not None and merge is None:
        block = _collect(checked, chosen)
        t3 = time.perf_counter()
        summary.seconds["augment"] = t3 - t2
        manifest = {"source": source_fingerprint(src), "settings": record,
                    "shard": [cfg.shard.index, cfg.shard.count]}  # fmt: skip
        write_shard(out, block, manifest, overwrite=cfg.overwrite, inputs=inputs)
        summary.seconds["write"] = time.perf_counter() - t3
    else:
        empty = lambda: _check_empty(summary, episodes)  # noqa: E731
        write_s = _write(src, out, checked, episodes, meta, settings, record, cfg, inputs, empty)
        summary.seconds["augment"] = time.perf_counter() - t2 - write_s
        summary.seconds["write"] = write_s
    summary.seconds["total"] = time.perf_counter() - t0
    summary.finish()
    return summary


def _counted(res: EpisodeResult, summary: AugmentSummary) -> EpisodeResult:
    """Check one result is finite and add it to the summary's counts."""
    _check_finite(res)
    valid = res.labels[F.VALID]
    summary.count(res.rows, len(valid), int((valid.sum(axis=1) > 0).sum()))
    return res


def _check_empty(summary: AugmentSummary, episodes: list[EpisodeData]) -> None:
    """A full run (or merge) that made 0 label sets raises :class:`EmptyOutputError`."""
    if summary.accepted == 0:
        unnamed = all(s.target_id <= 0 for e in episodes for s in e.subtasks)
        raise EmptyOutputError(f"0 label sets written: {summary.empty_reason(unnamed=unnamed)}")


def _check_finite(res: EpisodeResult) -> None:
    """Never write a non-finite number (the sentinel of an empty slot is -1, D2)."""
    for key, values in res.labels.items():
        v = np.asarray(values)
        if not np.issubdtype(v.dtype, np.floating):
            continue
        bad = ~np.isfinite(v.reshape(len(v), -1)).all(axis=1)
        if bad.any():
            raise DatasetError(
                f"augment produced a non-finite {key} at episode {res.episode} frame "
                f"{int(np.flatnonzero(bad)[0])}; nothing was written"
            )


def _run(jobs: Iterable[EpisodeData], frames: int, settings: AugmentSettings,
         cfg: AugmentConfig) -> Iterator[EpisodeResult]:  # fmt: skip
    bar = tqdm(total=frames, desc=f"augment ({cfg.method})", unit="frame",
               disable=not cfg.progress)  # fmt: skip
    done: Callable[[EpisodeResult], None] = lambda r: bar.update(len(r.labels[F.VALID]))  # noqa: E731
    try:
        yield from run_ordered(augment_episode, jobs, settings, engine=cfg.engine_spec(),
                               on_done=done)  # fmt: skip
    finally:
        bar.close()


def _write(
    src: Path,
    out: Path,
    results: Iterable[EpisodeResult],
    episodes: list[EpisodeData],
    meta: Any,
    settings: AugmentSettings,
    record: dict[str, Any],
    cfg: AugmentConfig,
    inputs: list[Path],
    finish: Callable[[], None],
) -> float:
    """Write DST while the results arrive; returns the seconds spent writing.

    ``finish`` runs after the last result, before DST is renamed into place; what it
    raises leaves nothing behind.
    """
    feats = F.augment_features(
        episodes[0].actions.shape[1], settings.slots, chunk=settings.chunk, plan=settings.plan
    )
    writing = 0.0
    with labelled_output(src, out, features=feats, overwrite=cfg.overwrite,
                         inputs=inputs) as stream:  # fmt: skip
        report = ReportStream(stream.root / RAIN_DIR, record)
        for res in results:
            t = time.perf_counter()
            stream.add_episode(res.episode, res.labels)
            report.add(res.rows)
            writing += time.perf_counter() - t
        finish()
        t = time.perf_counter()
        report.close()
        write_rain_meta(stream.root, augmented_meta(meta, feats, record))
    return writing + time.perf_counter() - t
