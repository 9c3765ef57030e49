"""Per-file and per-episode checks of :mod:`dataset_tools.integrity` (columns, numbers,
timestamps, the episode table). Each returns :class:`~dataset_tools.integrity.Problem`
rows whose message names the file, episode, frame and feature."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools.lerobot_info import Feature, LeRobotInfo
from dataset_tools.problems import TIMESTAMP_TOL_S, Problem

_NUMERIC = ("observation.", "action", "label.")
_INDEX = ("timestamp", "frame_index", "episode_index")


def _float_feature(key: str, ft: Feature) -> bool:
    return ft.dtype.startswith("float") and key.startswith(_NUMERIC)


def _stored_width(kind: Any) -> int | None:
    """Values per frame of a column not read (fixed-size lists and scalars; None: unknown)."""
    size = getattr(kind, "list_size", None)
    if size is not None:
        return int(size)
    return None if hasattr(kind, "value_type") or hasattr(kind, "num_fields") else 1


def _first_non_finite(pieces: Iterable[tuple[int, np.ndarray]]
                      ) -> tuple[int, int, Any, int] | None:  # fmt: skip
    """(row, component, value, count of all) of the first non-finite value, or None."""
    first: tuple[int, int, Any] | None = None
    count = 0
    for row, m in pieces:
        bad = ~np.isfinite(m.astype(np.float64, copy=False))
        if bad.any():
            count += int(bad.sum())
            if first is None:
                i, j = (int(v[0]) for v in np.nonzero(bad))
                first = (row + i, j, m[i, j])
    return None if first is None else (*first, count)


def check_table(
    root: Path,
    info: LeRobotInfo,
    path: Path,
    schema: Any,
    table: Any,
    matrix: Callable[[Any, int], np.ndarray],
    slices: Callable[[str], Iterable[tuple[int, np.ndarray]]],
) -> tuple[list[Problem], dict[int, int]]:
    """Columns, widths, finite numbers and timestamps of one data file.

    Args:
        root: Dataset root.
        info: The dataset's ``meta/info.json``.
        path: The data file.
        schema: Its Arrow schema.
        table: Its index columns (``timestamp``, ``frame_index``, ``episode_index``).
        matrix: Arrow column -> (rows, D) values.
        slices: Feature -> ``(first row, (rows, D) values)`` pieces of its column, in order
            (memory holds one piece, not the file's column).

    Returns:
        The problems, and the rows of each episode in this file.
    """
    rel, n, out = path.relative_to(root), table.num_rows, []
    names = set(schema.names)
    missing = [
        k
        for k in (*info.features, *_INDEX)
        if k not in names and not (k in info.features and info.features[k].dtype == "video")
    ]
    out += [
        Problem("columns", f"{rel}: column {k!r} is missing (meta/info.json declares it)")
        for k in dict.fromkeys(missing)
    ]
    if any(k in missing for k in _INDEX):
        return out, {}
    ep = matrix(table["episode_index"], n).reshape(-1).astype(np.int64)
    fi = matrix(table["frame_index"], n).reshape(-1).astype(np.int64)
    for key, ft in info.features.items():
        if key in missing or ft.dtype in ("video", "image", "string") or key in _INDEX:
            continue
        width = ft.size
        floating = ft.dtype.startswith("float")
        pieces = iter(slices(key)) if floating else iter(())
        first = next(pieces, None)
        have = first[1].shape[1] if first is not None else _stored_width(schema.field(key).type)
        if n and have is not None and have != width:
            out.append(
                Problem(
                    "columns",
                    f"{rel}: {key} has {have} values per frame; "
                    f"meta/info.json says shape {list(ft.shape)}",
                )
            )
            continue
        if not _float_feature(key, ft):
            continue
        found = _first_non_finite(itertools.chain([first] if first else [], pieces))
        if found is not None:
            i, j, value, count = found
            out.append(
                Problem(
                    "finite",
                    f"{rel}: episode {ep[i]} frame {fi[i]}: {key}[{j}] "
                    f"is {value} ({count} non-finite values)",
                )
            )
    ts = matrix(table["timestamp"], n).reshape(-1).astype(np.float64)
    step = 1.0 / info.fps
    starts = np.flatnonzero(np.r_[True, ep[1:] != ep[:-1]]) if n else np.zeros(0, int)
    stops = np.r_[starts[1:], n]
    counts: dict[int, int] = {}
    for a, b in zip(starts, stops, strict=True):
        e = int(ep[a])
        if e in counts:
            out.append(Problem("episodes", f"{rel}: rows of episode {e} are not contiguous"))
        counts[e] = counts.get(e, 0) + int(b - a)
        if not np.array_equal(fi[a:b], np.arange(b - a) + fi[a]):
            k = int(np.flatnonzero(fi[a:b] != np.arange(b - a) + fi[a])[0])
            out.append(
                Problem(
                    "episodes",
                    f"{rel}: episode {e} row {a + k}: frame_index "
                    f"{fi[a + k]}, expected {fi[a] + k}",
                )
            )
        bad = ~(np.abs(np.diff(ts[a:b]) - step) <= TIMESTAMP_TOL_S)
        if bad.any():
            k = int(np.flatnonzero(bad)[0]) + 1
            out.append(
                Problem(
                    "timestamps",
                    f"{rel}: episode {e} frame {fi[a + k]}: timestamp "
                    f"{ts[a + k]:.6f} s follows {ts[a + k - 1]:.6f} s; expected "
                    f"steps of 1/fps = {step:.6f} s (within {TIMESTAMP_TOL_S} s)",
                )
            )
    return out, counts


def check_episode_table(
    root: Path, info: LeRobotInfo, eps: list[dict[str, Any]], rows: dict[int, int]
) -> list[Problem]:
    """``meta/episodes`` against the data rows and the totals of ``meta/info.json``."""
    where, out = "meta/episodes", []
    index = [int(r["episode_index"]) for r in eps]
    if index != list(range(len(eps))):
        out.append(
            Problem("episodes", f"{where}: episode indices {index[:10]} are not 0..{len(eps) - 1}")
        )
    prev_stop = 0
    for r in eps:
        e, a, b = int(r["episode_index"]), int(r["dataset_from_index"]), int(r["dataset_to_index"])
        if int(r.get("length", b - a)) != b - a or a != prev_stop:
            out.append(
                Problem(
                    "episodes",
                    f"{where}: episode {e}: rows {a}..{b} with length "
                    f"{r.get('length')} do not follow row {prev_stop}",
                )
            )
        if rows.get(e, 0) != b - a:
            out.append(
                Problem(
                    "episodes",
                    f"{where}: episode {e} has {b - a} frames, the data "
                    f"files hold {rows.get(e, 0)}",
                )
            )
        prev_stop = b
    extra = sorted(set(rows) - set(index))
    if extra:
        out.append(Problem("episodes", f"{where}: data rows of episode(s) {extra} are not in it"))
    for key, value in (("total_episodes", len(eps)), ("total_frames", sum(rows.values()))):
        if key in info.raw and getattr(info, key) != value:
            given = getattr(info, key)
            out.append(
                Problem("episodes", f"meta/info.json: {key} is {given}, the dataset has {value}")
            )
    return out
