"""Label columns onto a LeRobot v3 dataset with pyarrow, streamed data file by data file.

The copy lerobot's ``add_features`` makes goes through pandas and ``Dataset.from_dict``:
every value of every column becomes a Python object on the way (about 9 GB at 77k frames
for augment's label sets). This writer keeps the data as Arrow arrays instead:

1. the source tree is copied except ``data/`` (videos file by file, never re-encoded;
   ``meta/episodes``, tasks and statistics as they are);
2. the caller appends label rows in data order (:meth:`LabelColumnWriter.append`, e.g.
   one episode at a time); as soon as the rows of a *group* are in, the group's source
   rows are read, the replaced columns dropped, the new ones built from the NumPy label
   arrays without Python objects, the table cast to the Arrow schema lerobot derives from
   ``info.json`` (:mod:`dataset_tools.arrow_schema`), and written with lerobot's own
   parquet settings (snappy, dictionary encoding) to the same chunk/file path. A group is
   a whole data file (one ``write_table``, one row group per file as before) unless the
   file's rows exceed ``group_bytes`` (decoded source + label bytes, 32 MiB); then the file
   is written as several row groups of at most that size (same values, other bytes);
3. ``meta/info.json`` gets the new feature entries (:meth:`LabelColumnWriter.close`).

Peak memory is one group plus one appended block, whatever the dataset's size. The result
loads with ``LeRobotDataset`` like a dataset ``add_features`` wrote. Statistics of the
added features are the caller's (:mod:`dataset_tools.stats`).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.arrow_schema import arrow_schema
from dataset_tools.lerobot_info import read_lerobot_info, write_lerobot_info
from rrs.core._optional import require
from rrs.core.errors import DatasetError


def _arrow_column(values: NDArray[Any], arrow_type: Any, name: str) -> Any:
    """An Arrow array of ``arrow_type`` (a scalar or fixed-size list) from (n,) / (n, D) values."""
    pa = require("pyarrow")
    arr = np.ascontiguousarray(values)
    if pa.types.is_fixed_size_list(arrow_type) or pa.types.is_list(arrow_type):
        width = int(np.prod(arr.shape[1:])) if arr.ndim > 1 else 1
        flat = pa.array(arr.reshape(-1), type=arrow_type.value_type)
        return pa.FixedSizeListArray.from_arrays(flat, width).cast(arrow_type)
    if arr.ndim > 1 and int(np.prod(arr.shape[1:])) != 1:
        raise DatasetError(f"{name}: values of shape {arr.shape} for a scalar feature")
    return pa.array(arr.reshape(-1), type=arrow_type)


#: Decoded (in-memory Arrow) bytes of source + label rows written as one row group.
GROUP_BYTES = 32 * 2**20

#: Rows decoded at a time, and the read buffer, when a file is read in pieces: without
#: them pyarrow decodes a whole row group (a 30k-row file: 700 MB for 320 MB of data).
READ_ROWS, READ_BUFFER = 1024, 2**20


def _decoded_row_bytes(pf: Any) -> float:
    """In-memory bytes per row of a parquet file's columns once decoded.

    Fixed-width columns (scalars, fixed-size lists) are exact; others (strings, images)
    take the file's uncompressed column-chunk size per row. The file's own metadata
    understates segmentation maps about 8 x (dictionary and run-length encoded).
    """
    pa = require("pyarrow")
    meta = pf.metadata
    rows = max(meta.num_rows, 1)
    other = 0.0
    total = 0.0
    for j, field in enumerate(pf.schema_arrow):
        t, width = field.type, 1
        while pa.types.is_fixed_size_list(t):
            width, t = width * t.list_size, t.value_type
        try:
            total += width * t.bit_width / 8
        except ValueError:  # not fixed-width
            other += sum(meta.row_group(i).column(j).total_uncompressed_size
                         for i in range(meta.num_row_groups)) / rows  # fmt: skip
    return total + other


def _row_groups(path: Path, keep: list[str], group_rows: int) -> Iterator[Any]:
    """The ``keep`` columns of a data file as tables of ``group_rows`` rows (the last fewer)."""
    pa, pq = require("pyarrow"), require("pyarrow.parquet")
    pending: list[Any] = []
    held = 0
    source = pq.ParquetFile(path, buffer_size=READ_BUFFER)
    for batch in source.iter_batches(batch_size=min(group_rows, READ_ROWS), columns=keep):
        pending.append(batch)
        held += batch.num_rows
        while held >= group_rows:
            table = pa.Table.from_batches(pending)
            yield table.slice(0, group_rows)
            rest = table.slice(group_rows)
            pending, held = rest.to_batches(), rest.num_rows
    if held:
        yield pa.Table.from_batches(pending)


class LabelColumnWriter:
    """Copy dataset ``src`` to the new directory ``dst`` with label columns added or replaced.

    Rows are appended in data order (any block size); call :meth:`close` after the last.

    Args:
        src: Source dataset root (only read).
        dst: Destination root; must not exist.
        infos: Feature name -> lerobot feature entry (dtype, shape, names) of each column.
        group_bytes: Largest row group, in uncompressed bytes of source and label row.
    """

    def __init__(self, src: Path, dst: Path, *, infos: dict[str, dict[str, Any]],
                 group_bytes: int = GROUP_BYTES) -> None:  # fmt: skip
        pq = require("pyarrow.parquet")
        self.src, self.dst = Path(src), Path(dst)
        info = read_lerobot_info(self.src).to_dict()
        top = self.src
        shutil.copytree(top, self.dst, ignore=lambda d, _n: ["data"] if Path(d) == top else [])
        features = {**info["features"], **{k: dict(v) for k, v in infos.items()}}
        for entry in features.values():
            entry["shape"] = list(entry["shape"])
        info["features"] = features
        self._info = info
        self._schema = arrow_schema(info["features"])
        self._names = list(infos)
        label_bytes = sum(
            int(np.prod(infos[k]["shape"])) * np.dtype(infos[k]["dtype"]).itemsize for k in infos
        )
        self._files: list[tuple[Path, int, int]] = []  # path, rows, rows per group
        for path in sorted((self.src / "data").glob("*/*.parquet")):
            pf = pq.ParquetFile(path)
            rows = pf.metadata.num_rows
            per_row = _decoded_row_bytes(pf) + label_bytes
            self._files.append((path, rows, max(1, min(rows, int(group_bytes // per_row)))))
        self.total = int(info["total_frames"])
        self.written = 0
        self._buf: dict[str, list[NDArray[Any]]] = {k: [] for k in self._names}
        self._held = 0
        self._file = 0  # index into _files of the file being written
        self._groups: Iterator[Any] | None = None
        self._writer: Any = None
        self._file_rows = 0  # rows of the current file written

    def append(self, columns: dict[str, NDArray[Any]]) -> None:
        """Append the next rows: feature name -> values (n,) or (n, D), one n for all.

        Raises:
            DatasetError: A feature is missing, unknown, or its length differs.
        """
        if sorted(columns) != sorted(self._names):
            raise DatasetError(
                f"{self.src}: label rows for {sorted(columns)}, expected {sorted(self._names)}"
            )
        n = len(columns[self._names[0]])
        for name in self._names:
            if len(columns[name]) != n:
                raise DatasetError(
                    f"{self.src}: {name} has {len(columns[name])} rows in a block of {n}"
                )
            self._buf[name].append(np.asarray(columns[name]))
        self._held += n
        self._drain()

    def _take(self, n: int) -> dict[str, NDArray[Any]]:
        """The first ``n`` buffered rows of every column (removed from the buffer)."""
        out = {}
        for name in self._names:
            parts = self._buf[name]
            whole = parts[0] if len(parts) == 1 else np.concatenate(parts)
            out[name] = whole[:n]
            self._buf[name] = [whole[n:]] if n < len(whole) else []
        self._held -= n
        return out

    def _drain(self) -> None:
        """Write every group whose label rows are all buffered."""
        pq = require("pyarrow.parquet")
        while self._file < len(self._files):
            path, rows, group = self._files[self._file]
            need = min(group, rows - self._file_rows)
            if self._held < need:
                return
            out = self.dst / path.relative_to(self.src)
            out.parent.mkdir(parents=True, exist_ok=True)
            labels = self._take(need)
            if group >= rows:  # the whole file at once, exactly as it always was written
                table = self._table(pq.read_table(path), labels)
                pq.write_table(table, out, compression="snappy", use_dictionary=True)
            else:
                if self._groups is None:
                    keep = [c for c in pq.ParquetFile(path).schema_arrow.names
                            if c not in self._buf]  # fmt: skip
                    self._groups = _row_groups(path, keep, group)
                    self._writer = pq.ParquetWriter(out, self._schema, compression="snappy",
                                                    use_dictionary=True)  # fmt: skip
                self._writer.write_table(self._table(next(self._groups), labels))
            self._file_rows += need
            self.written += need
            if self._file_rows == rows:
                if self._writer is not None:
                    self._writer.close()
                self._writer, self._groups = None, None
                self._file, self._file_rows = self._file + 1, 0

    def _table(self, source: Any, labels: dict[str, NDArray[Any]]) -> Any:
        """Source rows without the replaced columns, plus ``labels``, in lerobot's schema."""
        table = source.select([c for c in source.column_names if c not in labels])
        if table.num_rows != len(labels[self._names[0]]):
            raise DatasetError(f"{self.src}: a data file has {table.num_rows} rows, labels "
                               f"{len(labels[self._names[0]])}")  # fmt: skip
        for name in self._names:
            col = _arrow_column(labels[name], self._schema.field(name).type, name)
            table = table.append_column(name, col)
        return table.select(self._schema.names).cast(self._schema)

    def close(self) -> None:
        """Check every row was written and write ``meta/info.json``.

        Raises:
            DatasetError: Fewer or more label rows than the dataset has.
        """
        if self._writer is not None:
            self._writer.close()
        rows = sum(r for _, r, _ in self._files)
        if self._held or self.written != rows:
            raise DatasetError(
                f"{self.src}: {self.written + self._held} label rows for a dataset of {rows}"
            )
        if rows != self.total:
            raise DatasetError(f"{self.src}: data/ holds {rows} rows, meta/info.json says "
                               f"{self.total}")  # fmt: skip
        write_lerobot_info(self.dst, self._info)


def write_label_columns(
    src: Path,
    dst: Path,
    *,
    infos: dict[str, dict[str, Any]],
    columns: dict[str, NDArray[Any]],
    group_bytes: int = GROUP_BYTES,
) -> None:
    """Copy dataset ``src`` to the new directory ``dst`` with label columns added or replaced.

    Args:
        src: Source dataset root (only read).
        dst: Destination root; must not exist.
        infos: Feature name -> lerobot feature entry (dtype, shape, names) of each column.
        columns: Feature name -> values for every row of ``src`` in data order, shape
            (N,) or (N, D) with D the entry's flat size.
        group_bytes: See :class:`LabelColumnWriter`.

    Raises:
        DatasetError: A column's length or width does not match the dataset.
    """
    total = read_lerobot_info(src).total_frames
    for name, values in columns.items():
        if len(values) != total:
            raise DatasetError(f"{src}: {name} has {len(values)} rows, the dataset {total}")
    writer = LabelColumnWriter(src, dst, infos=infos, group_bytes=group_bytes)
    writer.append(columns)
    writer.close()
