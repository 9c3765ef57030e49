"""The loader-level input check every stage runs before trusting a dataset.

:func:`find_problems` reads only metadata, the numeric parquet columns and (cheaply) the
videos, and returns every :class:`Problem` it finds; :func:`check_dataset` raises the
first few as one :class:`~rrs.core.errors.DatasetError`. Checks, each naming file, episode,
frame and feature:

- ``files``: ``meta/info.json``, ``meta/tasks.parquet``, ``meta/episodes/``, and every data
  and video file the episode table refers to exist (instead of lerobot's "Cannot reach
  huggingface.co ... offline mode");
- ``columns``: every non-video feature of ``info.json`` is a parquet column of its width;
- ``episodes``: the episode table agrees with the data (rows, lengths, totals);
- ``finite``: state, action, observation and label numbers are finite;
- ``timestamps``: strictly increasing at 1/fps (within :data:`TIMESTAMP_TOL_S`) per episode;
- ``videos``: fps matches ``info.json``, every file decodes to its frame count
  (:mod:`dataset_tools.video_check`).
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools.frame_checks import check_episode_table, check_table
from dataset_tools.lerobot_info import LeRobotInfo, read_lerobot_info
from dataset_tools.problems import Problem
from dataset_tools.video_check import check_videos
from rrs.core._optional import require
from rrs.core.errors import DatasetError

_NUMERIC_PREFIXES = ("observation.", "action", "label.")


def _read_parquet(path: Path, columns: list[str] | None = None) -> Any:
    pq = require("pyarrow.parquet")
    try:
        return pq.read_table(path, columns=columns)
    except (OSError, ValueError) as exc:  # pyarrow's ArrowInvalid is a ValueError
        raise DatasetError(f"{path}: cannot read this parquet file ({exc})") from exc


def read_episode_table(root: Path) -> list[dict[str, Any]]:
    """Rows of ``meta/episodes/*/*.parquet`` (stats columns left out), by episode index."""
    files = sorted((root / "meta" / "episodes").glob("*/*.parquet"))
    if not files:
        raise DatasetError(f"{root}: {root / 'meta' / 'episodes'}/*/*.parquet is missing")
    rows: list[dict[str, Any]] = []
    for f in files:
        try:  # the footer only: the stats columns are most of the file
            names = require("pyarrow.parquet").read_schema(f).names
        except (OSError, ValueError) as exc:
            raise DatasetError(f"{f}: cannot read this parquet file ({exc})") from exc
        rows += _read_parquet(f, [c for c in names if not c.startswith("stats/")]).to_pylist()
    return sorted(rows, key=lambda r: int(r.get("episode_index", -1)))


def referenced_files(
    root: Path, info: LeRobotInfo, eps: list[dict[str, Any]]
) -> dict[str, Path]:
    """Data and video files the episode table names: ``{"data" | video key: path}`` per file."""
    out: dict[str, Path] = {}
    for row in eps:
        e = row.get("episode_index")
        try:
            d = info.data_file(row["data/chunk_index"], row["data/file_index"])
            out[f"data:{d}"] = root / d
            for key in info.video_keys:
                v = info.video_file(key, row[f"videos/{key}/chunk_index"],
                                    row[f"videos/{key}/file_index"])  # fmt: skip
                out[f"{key}:{v}"] = root / v
        except KeyError as exc:
            raise DatasetError(f"{root}/meta/episodes: episode {e} has no {exc} entry") from exc
    return out


def check_files(root: str | Path) -> None:
    """Every file lerobot will open exists (raises :class:`DatasetError` naming the first)."""
    root = Path(root)
    info = read_lerobot_info(root)
    if not (root / "meta" / "tasks.parquet").is_file():
        raise DatasetError(f"{root}: {root / 'meta' / 'tasks.parquet'} is missing")
    for path in referenced_files(root, info, read_episode_table(root)).values():
        if not path.is_file():
            raise DatasetError(
                f"{root}: {path.relative_to(root)} is missing (the episode table refers to it)"
            )


def _matrix(column: Any, rows: int) -> np.ndarray:
    arr = column.combine_chunks()
    if hasattr(arr, "flatten") and hasattr(arr.type, "value_type"):
        values = np.asarray(arr.flatten().to_numpy(zero_copy_only=False))
        return values.reshape(rows, -1) if rows else values.reshape(0, 0)
    return np.asarray(arr.to_numpy(zero_copy_only=False)).reshape(rows, -1)


#: Rows of a numeric column checked at a time (a 273-wide float64 state: 36 MB).
CHECK_ROWS = 16384


def read_checked_columns(path: Path) -> tuple[Any, Any]:
    """(schema, table of the index columns) of one data file.

    The other numeric columns are read in slices by :func:`column_slices`; per-pixel maps
    and images stay on disk.
    """
    pq = require("pyarrow.parquet")
    try:
        schema = pq.read_schema(path)
    except (OSError, ValueError) as exc:
        raise DatasetError(f"{path}: cannot read this parquet file ({exc})") from exc
    want = {"timestamp", "frame_index", "episode_index"}
    return schema, _read_parquet(path, [c for c in schema.names if c in want])


def column_slices(path: Path, key: str) -> Iterator[tuple[int, np.ndarray]]:
    """``(first row, values (rows, D))`` of column ``key``, :data:`CHECK_ROWS` rows at a time."""
    pa, pq = require("pyarrow"), require("pyarrow.parquet")
    row = 0
    try:
        source = pq.ParquetFile(path, buffer_size=2**20)
        for batch in source.iter_batches(batch_size=CHECK_ROWS, columns=[key]):
            yield row, _matrix(pa.chunked_array([batch.column(0)]), batch.num_rows)
            row += batch.num_rows
    except (pa.ArrowInvalid, OSError) as exc:
        raise DatasetError(f"{path}: cannot read {key} ({exc})") from exc


def find_problems(root: str | Path, *, videos: bool = True) -> list[Problem]:
    """Every failed input check of the dataset at ``root`` (empty: the input is sound)."""
    root = Path(root)
    try:
        check_files(root)
        info = read_lerobot_info(root)
        eps = read_episode_table(root)
    except DatasetError as exc:
        return [Problem("files", str(exc))]
    files = sorted(
        {p for k, p in referenced_files(root, info, eps).items() if k.startswith("data:")}
    )
    problems: list[Problem] = []
    rows: dict[int, int] = {}
    for path in files:
        try:
            schema, table = read_checked_columns(path)
            found, counts = check_table(root, info, path, schema, table, _matrix,
                                        functools.partial(column_slices, path))  # fmt: skip
        except DatasetError as exc:
            return [*problems, Problem("files", str(exc))]
        problems += found
        for e, n in counts.items():
            rows[e] = rows.get(e, 0) + n
    problems += check_episode_table(root, info, eps, rows)
    if videos:
        problems += check_videos(root, info, eps)
    return problems


def check_dataset(root: str | Path, *, videos: bool = True) -> None:
    """Raise :class:`DatasetError` listing the first problems :func:`find_problems` finds."""
    problems = find_problems(root, videos=videos)
    if problems:
        more = f" (and {len(problems) - 3} more)" if len(problems) > 3 else ""
        raise DatasetError("; ".join(p.message for p in problems[:3]) + more)
