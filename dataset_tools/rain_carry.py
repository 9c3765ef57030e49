"""Carrying ``meta/rain/`` and ``meta/subtasks.parquet`` through episode edits.

lerobot's delete/split/merge tools drop both. Every file under ``meta/rain/`` is carried:

- JSON files: every *episode table* in them, at any depth, is re-indexed: a list whose
  rows are all objects with an integer ``"episode"`` key (``subtasks.json``, the
  ``extra.episodes`` rows of ``info.json``, per-episode rows of later reports such as
  ``rrs_report.json``). A subset keeps the rows of kept episodes, renumbered; a merge
  concatenates the sources' rows, each source's episodes offset by the episodes before it.
  Other values are kept; in a merge, a value that differs between sources is an error in
  ``info.json`` (outside ``extra``: the datasets would not share a meaning), and elsewhere
  keeps the first source's value and is reported.
- Other files (``scene.xml``, ``assets/``...) are copied; a merge requires them identical.
- ``meta/subtasks.parquet`` is copied (its indices are global, so subsets keep them). A
  merge needs the sources' tables equal, or, when no frame indexes them (no
  ``subtask_index`` feature), writes their union.
"""

from __future__ import annotations

import filecmp
import json
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dataset_tools.rain_meta import RAIN_DIR
from rrs.core._optional import require
from rrs.core.errors import DatasetError

SUBTASKS_PARQUET = Path("meta") / "subtasks.parquet"


@dataclass
class CarryReport:
    """What was carried: files (relative to the dataset root), re-indexed tables, notes."""

    files: list[str] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def is_episode_table(value: Any) -> bool:
    """Whether ``value`` is a non-empty list of objects with an integer ``"episode"``."""
    return (
        isinstance(value, list)
        and bool(value)
        and all(isinstance(r, dict) and type(r.get("episode")) is int for r in value)
    )


def _dump(data: Any) -> str:
    return json.dumps(data, indent=1 if isinstance(data, list) else 2, sort_keys=True) + "\n"


def _subset(data: Any, keep: dict[int, int], where: str, tables: list[str]) -> Any:
    if is_episode_table(data):
        tables.append(where)
        return [{**r, "episode": keep[r["episode"]]} for r in data if r["episode"] in keep]
    if isinstance(data, dict):
        return {k: _subset(v, keep, f"{where}.{k}", tables) for k, v in data.items()}
    return data


def _files(root: Path) -> list[Path]:
    d = root / RAIN_DIR
    rain = sorted(p.relative_to(root) for p in d.rglob("*") if p.is_file()) if d.is_dir() else []
    return rain + ([SUBTASKS_PARQUET] if (root / SUBTASKS_PARQUET).is_file() else [])


def carry_subset(src: Path, dst: Path, keep: dict[int, int]) -> CarryReport:
    """Carry ``src``'s RAIN files into ``dst`` keeping episodes ``keep`` (old -> new index)."""
    report = CarryReport()
    for rel in _files(src):
        (dst / rel).parent.mkdir(parents=True, exist_ok=True)
        report.files.append(str(rel))
        if rel.suffix == ".json":
            data = _read_json(src / rel)
            (dst / rel).write_text(_dump(_subset(data, keep, str(rel), report.tables)))
        else:
            shutil.copy2(src / rel, dst / rel)
    return report


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{path} is not valid JSON: {exc}") from exc


def _merge(vals: list[tuple[int, Any]], where: str, strict: bool, report: CarryReport) -> Any:
    datas = [v for _, v in vals]
    if any(is_episode_table(v) for v in datas) and all(isinstance(v, list) for v in datas):
        if not all(is_episode_table(v) or v == [] for v in datas):
            raise DatasetError(f"{where}: an episode table in one source is not in another")
        report.tables.append(where)
        return [{**r, "episode": r["episode"] + off} for off, v in vals for r in v]
    if all(isinstance(v, dict) for v in datas):
        keys = list(dict.fromkeys(k for v in datas for k in v))
        return {k: _merge([(o, v[k]) for o, v in vals if k in v], f"{where}.{k}",
                          strict and k != "extra", report) for k in keys}  # fmt: skip
    if all(v == datas[0] for v in datas):
        return datas[0]
    if strict:
        raise DatasetError(
            f"cannot merge: {where} differs between the datasets "
            f"({datas[0]!r} vs {next(v for v in datas if v != datas[0])!r})"
        )
    report.notes.append(f"{where} differs between the datasets; kept the first one's")
    return datas[0]


def _text(text: str) -> Callable[[Path], object]:
    return lambda dst: dst.write_text(text)


def _copy(src: Path) -> Callable[[Path], object]:
    return lambda dst: shutil.copy2(src, dst)


def _merge_subtasks(paths: list[Path], indexed: bool) -> Callable[[Path], object]:
    pd = require("pandas")
    tables = [pd.read_parquet(p) for p in paths]
    if all(t.equals(tables[0]) for t in tables[1:]):
        return _copy(paths[0])
    if indexed:
        raise DatasetError(f"cannot merge: {SUBTASKS_PARQUET} differs between the datasets "
                           "and their frames index it (subtask_index); give them one subtask "
                           "vocabulary first")  # fmt: skip
    names = list(dict.fromkeys(n for t in tables for n in t.index))
    col = tables[0].columns[0] if len(tables[0].columns) else "subtask_index"
    out = pd.DataFrame({col: range(len(names))}, index=pd.Index(names, name=tables[0].index.name))
    return lambda dst: out.to_parquet(dst)


def carry_merge(srcs: Sequence[Path], dst: Path | None, offsets: Sequence[int], *,
                subtask_indexed: bool) -> CarryReport:  # fmt: skip
    """Carry the RAIN files of ``srcs`` into the merge ``dst``; source i's episodes start
    at ``offsets[i]``. ``subtask_indexed``: the datasets have a ``subtask_index`` feature.
    With ``dst=None`` nothing is written: a check to run before merging the data.

    Raises:
        DatasetError: ``info.json`` values (outside ``extra``), non-JSON files, or
            indexed subtask vocabularies differ.
    """
    report = CarryReport()
    writes: list[tuple[Path, Callable[[Path], object]]] = []
    for rel in sorted({rel for s in srcs for rel in _files(s)}):
        have = [(off, s) for off, s in zip(offsets, srcs, strict=True) if (s / rel).is_file()]
        report.files.append(str(rel))
        if rel.suffix == ".json":
            vals = [(off, _read_json(s / rel)) for off, s in have]
            text = _dump(_merge(vals, str(rel), rel == RAIN_DIR / "info.json", report))
            writes.append((rel, _text(text)))
        elif rel == SUBTASKS_PARQUET:
            if subtask_indexed and len(have) < len(srcs):
                raise DatasetError(f"cannot merge: frames index subtasks but {rel} is missing "
                                   "from some datasets")  # fmt: skip
            writes.append((rel, _merge_subtasks([s / rel for _, s in have], subtask_indexed)))
        else:
            first = have[0][1] / rel
            for _, s in have[1:]:
                if not filecmp.cmp(first, s / rel, shallow=False):
                    raise DatasetError(f"cannot merge: {rel} differs between {have[0][1]} "
                                       f"and {s}")  # fmt: skip
            writes.append((rel, _copy(first)))
    if dst is not None:
        for rel, write in writes:
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            write(dst / rel)
    return report
