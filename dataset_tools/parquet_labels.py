"""Label columns onto a LeRobot v3 dataset with pyarrow, one data file at a time.

The copy lerobot's ``add_features`` makes goes through pandas and ``Dataset.from_dict``:
every value of every column becomes a Python object on the way (about 9 GB at 77k frames
for augment's label sets). This writer keeps the data as Arrow arrays instead:

1. the source tree is copied except ``data/`` (videos file by file, never re-encoded;
   ``meta/episodes``, tasks and statistics as they are);
2. each ``data/chunk-*/file-*.parquet`` is read as one Arrow table (lerobot caps a data
   file at ~100 MB), the replaced columns dropped, the new ones built from the NumPy
   label arrays without Python objects, the table cast to the Arrow schema lerobot derives
   from ``info.json`` (``get_hf_features_from_features``), and written with lerobot's own
   parquet settings (snappy, dictionary encoding) to the same chunk/file path;
3. ``meta/info.json`` gets the new feature entries.

Peak memory is one data file plus the label arrays the caller holds. The result loads
with ``LeRobotDataset`` like a dataset ``add_features`` wrote. Statistics of the added
features are the caller's (:mod:`dataset_tools.stats`).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs._optional import require
from rrs.errors import DatasetError


def _lerobot_features(info: dict[str, Any]) -> dict[str, Any]:
    """info.json's features with shapes as tuples (what lerobot's converters expect)."""
    return {k: {**ft, "shape": tuple(ft["shape"])} for k, ft in info["features"].items()}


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


def write_label_columns(
    src: Path,
    dst: Path,
    *,
    infos: dict[str, dict[str, Any]],
    columns: dict[str, NDArray[Any]],
) -> None:
    """Copy dataset ``src`` to the new directory ``dst`` with label columns added or replaced.

    Args:
        src: Source dataset root (only read).
        dst: Destination root; must not exist.
        infos: Feature name -> lerobot feature entry (dtype, shape, names) of each column.
        columns: Feature name -> values for every row of ``src`` in data order, shape
            (N,) or (N, D) with D the entry's flat size.

    Raises:
        DatasetError: A column's length or width does not match the dataset.
    """
    pq = require("pyarrow.parquet")
    utils = require("lerobot.datasets.utils")
    info = json.loads((src / "meta" / "info.json").read_text())
    shutil.copytree(src, dst, ignore=lambda d, _names: ["data"] if Path(d) == src else [])
    features = {**info["features"], **{k: dict(v) for k, v in infos.items()}}
    for entry in features.values():
        entry["shape"] = list(entry["shape"])
    info["features"] = features
    hf = utils.get_hf_features_from_features(_lerobot_features(info))
    schema = hf.arrow_schema
    total = int(info["total_frames"])
    for name, values in columns.items():
        if len(values) != total:
            raise DatasetError(f"{src}: {name} has {len(values)} rows, the dataset {total}")
    row = 0
    for path in sorted((src / "data").glob("*/*.parquet")):
        table = pq.read_table(path)
        keep = [c for c in table.column_names if c not in columns]
        table = table.select(keep)
        n = table.num_rows
        for name, values in columns.items():
            col = _arrow_column(values[row : row + n], schema.field(name).type, name)
            table = table.append_column(name, col)
        table = table.select(schema.names).cast(schema)
        out = dst / path.relative_to(src)
        out.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(table, out, compression="snappy", use_dictionary=True)
        row += n
    if row != total:
        raise DatasetError(f"{src}: data/ holds {row} rows, meta/info.json says {total}")
    utils.write_info(info, dst)
