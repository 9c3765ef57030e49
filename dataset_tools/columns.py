"""Column readers of a LeRobot v3 dataset's files (the data contract's reading side).

The ``data/*/*.parquet`` columns, read with pyarrow (videos are
never decoded). Fixed-size-list columns come back as (rows, D) arrays, scalars as (rows,),
image columns as lists of PNG bytes. Every failure is a :class:`~rrs.core.errors.DatasetError`
naming the file or feature. Producers (``rrs augment``) and checkers (``rrs validate``)
both read through here; neither reads through the other.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require
from rrs.core.errors import DatasetError


def data_files(root: Path) -> list[Path]:
    """The data parquet files in row order."""
    files = sorted((Path(root) / "data").glob("*/*.parquet"))
    if not files:
        raise DatasetError(f"{root}: no data/*/*.parquet files")
    return files


def _read(path: Path, columns: list[str]) -> Any:
    pa, pq = require("pyarrow"), require("pyarrow.parquet")
    try:
        return pq.read_table(path, columns=columns)
    except (pa.ArrowInvalid, OSError, KeyError) as exc:
        raise DatasetError(f"{path}: cannot read columns {columns}: {exc}") from exc


def _matrix(col: Any, *, where: str = "") -> NDArray[Any]:
    """A list (fixed-size or not) or scalar arrow column -> (N, D) or (N,) numpy.

    lerobot writes fixed-size lists, but its ``merge_datasets`` rewrites datasets without
    image features through pandas, which stores variable-size lists of equal length.
    """
    pa = require("pyarrow")
    col = col.combine_chunks()
    if hasattr(col.type, "list_size"):
        return np.asarray(col.flatten()).reshape(len(col), col.type.list_size)
    if pa.types.is_list(col.type) or pa.types.is_large_list(col.type):
        sizes = np.unique(np.asarray(col.value_lengths()))
        if len(sizes) > 1:
            raise DatasetError(f"{where}: a list column holds vectors of sizes {sizes.tolist()}")
        return np.asarray(col.flatten()).reshape(len(col), int(sizes[0]) if len(col) else 0)
    return np.asarray(col)


def read_columns(root: Path, numeric: list[str], images: list[str]) -> dict[str, Any]:
    """Columns of every data file, concatenated in row order (images as lists of bytes).

    Args:
        root: Dataset root.
        numeric: Numeric features, each returned as (rows, D) or (rows,).
        images: Image features stored in the parquet files, each returned as a list of
            PNG bytes, one per row.
    """
    out: dict[str, list[Any]] = {k: [] for k in (*numeric, *images)}
    for path in data_files(root):
        table = _read(path, [*numeric, *images])
        for k in numeric:
            out[k].append(_matrix(table.column(k), where=f"{path}: {k}"))
        for k in images:
            out[k].extend(table.column(k).combine_chunks().field("bytes").to_pylist())
    return {k: (np.concatenate(v) if k in numeric else v) for k, v in out.items()}


def read_rows(path: Path, keys: list[str], start: int, stop: int) -> dict[str, NDArray[Any]]:
    """Rows ``start:stop`` of numeric columns of one data file: (rows, D) or (rows,) each."""
    table = _read(path, keys)
    return {k: _matrix(table.column(k).slice(start, stop - start), where=f"{path}: {k}")
            for k in keys}  # fmt: skip
