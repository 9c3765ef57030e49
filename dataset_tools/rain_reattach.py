"""``rrs reattach``: give ``meta/rain`` back to a dataset lerobot's own edit tools wrote.

lerobot's ``delete_episodes``, ``split_dataset``, ``merge_datasets``, ``remove_feature`` and
``lerobot-edit-dataset`` keep every per-frame feature (all ``label.*`` columns, with their
statistics) but drop ``meta/rain/`` and ``meta/subtasks.parquet``. What was lost is
dataset-level (vocabulary, objects, robot, action space, cameras, scene, label parameters)
or a per-episode table (subtasks, the candidate report, generator rows). Both come back from
the source dataset(s): each episode of the edited dataset is matched to its source episode
by content (a hash of its length, ``action`` and ``observation.state`` values, which no
edit tool changes), and the per-episode tables are re-indexed exactly as ``rrs split`` /
``rrs merge`` / ``rrs delete-episodes`` do (:mod:`dataset_tools.rain_carry`).

The edited dataset is never modified: the result is a copy at ``out``.

Example::

    lerobot-edit-dataset --repo_id x --root data/demo --operation.type delete_episodes ...
    rrs reattach data/demo/local/x --source data/demo --out data/demo_fixed
"""

from __future__ import annotations

import hashlib
import shutil
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dataset_tools import schema
from dataset_tools.columns import read_columns
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import atomic_output_dir
from dataset_tools.rain_carry import carry_merge, carry_subset
from dataset_tools.rain_meta import RAIN_DIR
from rrs.core.errors import ConfigError, DatasetError

_KEYS = (schema.ACTION, schema.STATE)


@dataclass
class ReattachSummary:
    """What ``rrs reattach`` did: the episode mapping and the carried files."""

    dataset: str
    out: str
    mapping: dict[int, tuple[int, int]] = field(default_factory=dict)  # dst -> (source, ep)
    files: list[str] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def to_text(self) -> str:
        """A one-screen human summary."""
        srcs = sorted({s for s, _ in self.mapping.values()})
        lines = [
            f"reattached meta/rain to {self.dataset} -> {self.out}",
            f"  episodes : {len(self.mapping)} matched by content to source(s) {srcs}",
            f"  files    : {', '.join(self.files) or 'none'}",
            f"  re-indexed tables: {', '.join(dict.fromkeys(self.tables)) or 'none'}",
        ]
        return "\n".join(lines + [f"  note: {n}" for n in self.notes])


def episode_fingerprints(root: Path) -> list[str]:
    """Per episode (in episode order), a hash of its length and its action and state values."""
    info = read_lerobot_info(root)
    keys = [k for k in _KEYS if k in info.features]
    if not keys:
        raise DatasetError(f"{root}: neither action nor observation.state to match episodes by")
    cols = read_columns(root, ["episode_index", *keys], [])
    ep = np.asarray(cols["episode_index"]).reshape(-1)
    out: dict[int, str] = {}
    for e in np.unique(ep):
        rows = np.flatnonzero(ep == e)
        h = hashlib.sha256(str(len(rows)).encode())
        for k in keys:
            h.update(np.ascontiguousarray(np.asarray(cols[k])[rows], dtype=np.float32).tobytes())
        out[int(e)] = h.hexdigest()
    return [out[e] for e in sorted(out)]


def match_episodes(dst: Path, sources: Sequence[Path]) -> dict[int, tuple[int, int]]:
    """Each episode of ``dst`` -> (source index, source episode), matched by content.

    Raises:
        DatasetError: An episode of ``dst`` is in no source.
    """
    where: dict[str, tuple[int, int]] = {}
    for i, src in enumerate(sources):
        for e, fp in enumerate(episode_fingerprints(src)):
            where.setdefault(fp, (i, e))
    out = {}
    for e, fp in enumerate(episode_fingerprints(dst)):
        if fp not in where:
            raise DatasetError(
                f"{dst}: episode {e} matches no episode of {[str(s) for s in sources]} "
                "(its action/observation.state values differ); give the dataset it came from"
            )
        out[e] = where[fp]
    return out


def reattach(dataset: str | Path, sources: Sequence[str | Path], *, out: str | Path,
             overwrite: bool = False) -> ReattachSummary:  # fmt: skip
    """Copy ``dataset`` to ``out`` with the ``meta/rain`` of ``sources`` re-indexed onto it.

    One source: any subset or reordering of its episodes (delete, split, remove_feature).
    Several: their merge, each source's episodes in order one after the other (lerobot's
    ``merge_datasets``).

    Raises:
        ConfigError: No source, a source without ``meta/rain``, or a merge not in order.
        DatasetError: An episode matches no source, or the sources' metadata disagree.
    """
    dst, srcs = Path(dataset), [Path(s) for s in sources]
    if not srcs:
        raise ConfigError("reattach: give the source dataset(s) with --source")
    for s in srcs:
        if not (s / RAIN_DIR / "info.json").is_file():
            raise ConfigError(f"reattach: source {s} has no {RAIN_DIR}/info.json")
    mapping = match_episodes(dst, srcs)
    summary = ReattachSummary(dataset=str(dst), out=str(Path(out).absolute()), mapping=mapping)
    inputs = [Path(dataset), *(Path(s) for s in sources)]
    with atomic_output_dir(out, overwrite=overwrite, create=False, inputs=inputs) as tmp:
        shutil.copytree(dst, tmp)
        shutil.rmtree(tmp / RAIN_DIR, ignore_errors=True)
        if len(srcs) == 1:
            report = carry_subset(srcs[0], tmp, {old: new for new, (_, old) in mapping.items()})
        else:
            counts = [len(episode_fingerprints(s)) for s in srcs]
            offsets = [sum(counts[:i]) for i in range(len(srcs))]
            order = [(i, e) for i, n in enumerate(counts) for e in range(n)]
            if [mapping[e] for e in sorted(mapping)] != order:
                raise ConfigError(
                    "reattach: with several sources the dataset must be their merge in the "
                    "order given (every episode of each, one source after the other)"
                )
            indexed = "subtask_index" in read_lerobot_info(dst).features
            report = carry_merge(srcs, tmp, offsets, subtask_indexed=indexed)
    summary.files, summary.tables, summary.notes = report.files, report.tables, report.notes
    return summary
