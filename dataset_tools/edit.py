"""``rrs delete-episodes``, ``rrs split`` and ``rrs merge``: lerobot 0.4.4's dataset tools,
with ``meta/rain/`` and ``meta/subtasks.parquet`` carried along (see
:mod:`dataset_tools.rain_carry` for how their episode tables are re-indexed).

Sources are never modified; each output is written to a temporary sibling and renamed
into place when complete. Episode lists are validated here, so a bad request fails with
a :class:`~rrs.core.errors.ConfigError` before anything is written.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools.integrity import check_dataset
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import (
    atomic_output_dir,
    check_output_path,
    open_dataset,
    write_marker,
)
from dataset_tools.rain_carry import CarryReport, carry_merge, carry_subset
from rrs.core._optional import require
from rrs.core.errors import ConfigError, DatasetError


@dataclass
class EditSummary:
    """What an edit wrote: per output directory its episodes and frames."""

    command: str
    outputs: dict[str, dict[str, int]] = field(default_factory=dict)
    carried: list[str] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def to_text(self) -> str:
        """A one-screen human summary."""
        lines = [f"{self.command}: {len(self.outputs)} dataset(s) in {self.seconds:.1f} s"]
        lines += [f"  {p}: {v['episodes']} episodes, {v['frames']} frames"
                  for p, v in self.outputs.items()]  # fmt: skip
        lines.append(f"  carried {len(self.carried)} RAIN file(s); re-indexed episode tables: "
                     + (", ".join(dict.fromkeys(self.tables)) or "none"))  # fmt: skip
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)

    def _add(self, out: Path, report: CarryReport) -> None:
        info = read_lerobot_info(out)
        self.outputs[str(out)] = {"episodes": info.total_episodes,
                                  "frames": info.total_frames}  # fmt: skip
        self.carried = sorted(set(self.carried) | set(report.files))
        self.tables += report.tables
        self.notes += report.notes


def _open(src: str | Path) -> Any:
    os.environ.setdefault("SVT_LOG", "1")  # quiet SVT-AV1 when lerobot re-encodes videos
    require("datasets").disable_progress_bars()
    check_dataset(src)
    ds = open_dataset(src)
    for key, ft in ds.meta.features.items():
        if ft["dtype"] not in ("image", "video") and len(ft["shape"]) > 1:
            raise DatasetError(
                f"{src}: feature {key} has shape {ft['shape']}; lerobot 0.4.4's "
                "tools need 1-D features (flatten it, logical shape in meta/rain)"
            )
    return ds


def _atomic(out: str | Path, overwrite: bool, write: Callable[[Path], None],
            inputs: Sequence[str | Path]) -> Path:  # fmt: skip
    """Run ``write(tmp)`` and rename ``tmp`` to ``out``; remove ``tmp`` on any failure."""
    with atomic_output_dir(out, overwrite=overwrite, create=False, inputs=inputs) as tmp:
        write(tmp)
    return Path(out).absolute()


def _check_episodes(episodes: Sequence[int], total: int, what: str) -> list[int]:
    eps = [int(e) for e in episodes]
    bad = sorted({e for e in eps if not 0 <= e < total})
    if bad:
        raise ConfigError(f"{what}: episode(s) {bad} do not exist (the dataset has 0..{total - 1})")
    if len(set(eps)) != len(eps):
        raise ConfigError(f"{what}: episodes listed twice: {eps}")
    return eps


def delete_episodes(src: str | Path, episodes: Sequence[int], *, out: str | Path,
                    overwrite: bool = False) -> EditSummary:  # fmt: skip
    """Write ``src`` without ``episodes`` to ``out``; the rest are renumbered in order."""
    check_output_path(out, overwrite=overwrite, inputs=[src])
    t0, ds = time.perf_counter(), _open(src)
    total = ds.meta.total_episodes
    drop = _check_episodes(episodes, total, "delete-episodes")
    if not drop or len(drop) == total:
        raise ConfigError(
            f"delete-episodes: deleting {len(drop)} of {total} episodes leaves nothing to write"
            if drop
            else "delete-episodes: no episode given"
        )
    keep = {old: new for new, old in enumerate(e for e in range(total) if e not in drop)}
    tools = require("lerobot.datasets.dataset_tools")
    summary = EditSummary(command="delete-episodes")
    report = CarryReport()

    def write(tmp: Path) -> None:
        nonlocal report
        tools.delete_episodes(ds, drop, output_dir=tmp, repo_id=f"rain/{Path(out).name}")
        report = carry_subset(ds.root, tmp, keep)

    summary._add(_atomic(out, overwrite, write, [src]), report)
    summary.seconds = time.perf_counter() - t0
    return summary


def split_indices(total: int, splits: Mapping[str, float | Sequence[int]]) -> dict[str, list[int]]:
    """Episode lists of a split given as lists or as fractions.

    Fractions take consecutive episodes: split i ends at ``floor(total * (f_0 + ... + f_i)
    + 0.5)``, so fractions adding up to 1 use every episode.

    Raises:
        ConfigError: an empty split, an episode in two splits or out of range, fractions
            that add up to more than 1, or a mix of lists and fractions.
    """
    if not splits:
        raise ConfigError("split: no split given")
    if all(isinstance(v, float) for v in splits.values()):
        fr = {k: float(v) for k, v in splits.items()}  # type: ignore[arg-type]
        if any(f <= 0 for f in fr.values()) or sum(fr.values()) > 1 + 1e-9:
            raise ConfigError(f"split: fractions {fr} must be > 0 and add up to at most 1")
        cum = np.cumsum(list(fr.values()))
        bounds = [int(np.floor(total * c + 0.5 + 1e-9)) for c in cum]
        starts = [0, *bounds[:-1]]
        out = {k: list(range(a, b)) for k, a, b in zip(fr, starts, bounds, strict=True)}
    elif any(isinstance(v, float) for v in splits.values()):
        raise ConfigError("split: give every split as episode lists, or every one as fractions")
    else:
        out = {k: _check_episodes(v, total, f"split {k}") for k, v in splits.items()}  # type: ignore[arg-type]
    seen: set[int] = set()
    for name, eps in out.items():
        if not eps:
            raise ConfigError(f"split: split {name!r} has no episodes")
        if seen & set(eps):
            raise ConfigError(f"split: episodes {sorted(seen & set(eps))} are in two splits")
        seen |= set(eps)
    return out


def split_dataset(src: str | Path, splits: Mapping[str, float | Sequence[int]], *,
                  out: str | Path, overwrite: bool = False) -> EditSummary:  # fmt: skip
    """Write each split of ``src`` as ``out/<name>`` (episodes renumbered in order)."""
    check_output_path(out, overwrite=overwrite, inputs=[src])
    t0, ds = time.perf_counter(), _open(src)
    idx = split_indices(ds.meta.total_episodes, splits)
    tools = require("lerobot.datasets.dataset_tools")
    summary = EditSummary(command="split")
    reports: dict[str, CarryReport] = {}

    def write(tmp: Path) -> None:
        tmp.mkdir()
        tools.split_dataset(ds, {k: sorted(v) for k, v in idx.items()}, output_dir=tmp)
        for name, eps in idx.items():
            keep = {old: new for new, old in enumerate(sorted(eps))}
            reports[name] = carry_subset(ds.root, tmp / name, keep)
            write_marker(tmp / name)

    root = _atomic(out, overwrite, write, [src])
    for name in idx:
        summary._add(root / name, reports[name])
    summary.seconds = time.perf_counter() - t0
    return summary


def merge_datasets(srcs: Sequence[str | Path], *, out: str | Path,
                   overwrite: bool = False) -> EditSummary:  # fmt: skip
    """Write the episodes of ``srcs``, in order, as one dataset at ``out``.

    Raises:
        DatasetError: the datasets differ in fps, robot type or features (named), or their
            RAIN metadata cannot be merged (see :func:`dataset_tools.rain_carry.carry_merge`).
    """
    t0 = time.perf_counter()
    if len(srcs) < 2:
        raise ConfigError("merge: give at least two datasets")
    check_output_path(out, overwrite=overwrite, inputs=srcs)
    dss = [_open(s) for s in srcs]
    ref = dss[0].meta
    for s, ds in zip(srcs[1:], dss[1:], strict=True):
        for what in ("fps", "robot_type"):
            if getattr(ds.meta, what) != getattr(ref, what):
                raise DatasetError(f"cannot merge: {what} of {s} is {getattr(ds.meta, what)}, "
                                   f"of {srcs[0]} {getattr(ref, what)}")  # fmt: skip
        diff = sorted(k for k in set(ds.meta.features) | set(ref.features)
                      if ds.meta.features.get(k) != ref.features.get(k))  # fmt: skip
        if diff:
            raise DatasetError(f"cannot merge: features {diff} differ between {srcs[0]} and {s}")
    offsets = [sum(d.meta.total_episodes for d in dss[:i]) for i in range(len(dss))]
    indexed = "subtask_index" in ref.features
    carry_merge([d.root for d in dss], None, offsets, subtask_indexed=indexed)  # check first
    tools = require("lerobot.datasets.dataset_tools")
    summary = EditSummary(command="merge")
    report = CarryReport()

    def write(tmp: Path) -> None:
        nonlocal report
        tools.merge_datasets(dss, output_repo_id=f"rain/{Path(out).name}", output_dir=tmp)
        report = carry_merge([d.root for d in dss], tmp, offsets, subtask_indexed=indexed)

    summary._add(_atomic(out, overwrite, write, srcs), report)
    summary.seconds = time.perf_counter() - t0
    return summary
