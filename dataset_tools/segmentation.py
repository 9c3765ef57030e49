"""The one reader of per-pixel label maps: ``label.segmentation.<view>`` -> (T, H, W) uint8.

Segmentation maps are stored flat in the data parquet files (docs/data-contract.md): one
``uint8`` vector of H*W instance ids per frame, row-major, 0 background; the logical shape
(H, W) is recorded in ``meta/rain`` ``shapes``. A target mask is ``maps == target_id``.
Optional per-object masks ``label.object_masks.<view>`` (``uint16``, bit id-1 set where
object ``id`` covers the pixel) are read the same way with :func:`read_id_maps`.

Where ``meta/rain`` is missing (lerobot's edit tools drop it), the shape is the camera's:
``observation.images.<view>`` is (H, W, 3) and the map holds H*W values.

Example::

    maps = read_segmentation(root, "agentview")                 # (N, H, W) uint8, all rows
    ep = read_segmentation(root, "wrist", start=a, stop=b)      # rows a..b-1
    for top, wrist in iter_id_maps(root, [seg_top, seg_wrist], lengths):  # episode by episode
        ...
    mask = maps == target_id                                    # (N, H, W) bool
    ids = id_maps(item["label.segmentation.wrist"][None], (64, 64))  # a lerobot item
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import has_rain_meta, read_rain_meta
from rrs.core._optional import require
from rrs.core.errors import DatasetError


def segmentation_views(features: Mapping[str, Any]) -> list[str]:
    """Views with a ``label.segmentation.<view>`` feature, in feature order."""
    p = schema.SEGMENTATION_PREFIX
    return [k[len(p) :] for k in features if k.startswith(p)]


def map_shape(root: str | Path, name: str) -> tuple[int, int]:
    """Logical (H, W) of the per-pixel feature ``name`` of the dataset at ``root``.

    From ``meta/rain`` ``shapes``, else from the view's camera image size.

    Raises:
        DatasetError: The feature is missing, or no shape matches its stored size.
    """
    root = Path(root)
    features = read_lerobot_info(root).features
    if name not in features:
        raise DatasetError(f"{root}: no feature {name}")
    size = features[name].size
    shape = read_rain_meta(root).shapes.get(name) if has_rain_meta(root) else None
    if shape is None:
        view = name.split(".", 2)[-1]
        cam = features.get(f"{schema.IMAGE_PREFIX}{view}")
        shape = list(cam.shape[:2]) if cam else None
    if shape is None or len(shape) != 2 or int(np.prod(shape)) != size:
        raise DatasetError(
            f"{root}: {name} holds {size} values per frame but its logical shape is "
            f"{shape} (meta/rain shapes, or the camera image size)"
        )
    return int(shape[0]), int(shape[1])


def id_maps(values: Any, shape: Sequence[int], *, name: str = "segmentation") -> NDArray[Any]:
    """Flat per-frame values (T, H*W) -> (T, H, W) maps in their stored integer dtype.

    Args:
        values: Stored values: numpy array, torch tensor or arrow column (T rows).
        shape: Logical (H, W).
        name: Feature name for error messages.
    """
    arr = np.asarray(values)
    h, w = int(shape[0]), int(shape[1])
    if arr.ndim != 2 or arr.shape[1] != h * w:
        raise DatasetError(f"{name}: stored values {arr.shape}, expected (T, {h * w})")
    if arr.dtype.kind not in "ui":
        raise DatasetError(f"{name}: stored dtype {arr.dtype}, expected an integer id map")
    return arr.reshape(len(arr), h, w)


def _files(root: Path) -> list[Path]:
    files = sorted((root / "data").glob("*/*.parquet"))
    if not files:
        raise DatasetError(f"{root}: no data/*/*.parquet files")
    return files


def read_id_maps(
    root: str | Path, name: str, *, start: int = 0, stop: int | None = None
) -> NDArray[Any]:
    """Rows ``start .. stop-1`` of the per-pixel feature ``name`` as (T, H, W) maps.

    Rows are dataset rows in data-file order (lerobot's ``index``). Only the files that
    hold the rows are read, only that column, with pyarrow (no lerobot, no video).

    Raises:
        DatasetError: Missing feature or shape, unreadable file, rows out of range.
    """
    pa, pq = require("pyarrow"), require("pyarrow.parquet")
    root = Path(root)
    h, w = map_shape(root, name)
    parts, offset = [], 0
    for path in _files(root):
        try:
            rows = pq.ParquetFile(path).metadata.num_rows
            a, b = max(start - offset, 0), rows if stop is None else min(stop - offset, rows)
            if a < b:
                col = pq.read_table(path, columns=[name]).column(name).slice(a, b - a)
                flat = np.asarray(col.combine_chunks().flatten())
                parts.append(id_maps(flat.reshape(b - a, -1), (h, w), name=f"{path}: {name}"))
        except (pa.ArrowInvalid, OSError, KeyError) as exc:
            raise DatasetError(f"{path}: cannot read {name}: {exc}") from exc
        offset += rows
    end = offset if stop is None else stop
    if not 0 <= start <= end <= offset:
        raise DatasetError(f"{root}: rows {start}..{end} of {name} outside 0..{offset}")
    if not parts:
        return np.zeros((0, h, w), dtype=np.uint8)
    return np.concatenate(parts)


def iter_id_maps(
    root: str | Path, names: Sequence[str], lengths: Iterable[int], *, batch_rows: int = 1024
) -> Iterator[list[NDArray[Any]]]:
    """Consecutive row blocks of per-pixel features, streamed: one list per block.

    The files are read ``batch_rows`` rows at a time, so memory holds one block (e.g. one
    episode) plus one batch, whatever the dataset's size.

    Args:
        root: Dataset root.
        names: Per-pixel features.
        lengths: Rows of each block, in data order from row 0 (e.g. episode lengths).
        batch_rows: Rows read at a time.

    Yields:
        Per block, the (T, H, W) maps of each of ``names``, in that order.

    Raises:
        DatasetError: Missing feature or shape, unreadable file, too few rows.
    """
    pa, pq = require("pyarrow"), require("pyarrow.parquet")
    root = Path(root)
    shapes = [map_shape(root, n) for n in names]

    def batches() -> Iterator[tuple[Path, Any]]:
        for path in _files(root):
            try:
                source = pq.ParquetFile(path, buffer_size=2**20)  # no whole row group
                for batch in source.iter_batches(batch_size=batch_rows, columns=list(names)):
                    yield path, batch
            except (pa.ArrowInvalid, OSError, KeyError) as exc:
                raise DatasetError(f"{path}: cannot read {list(names)}: {exc}") from exc

    source = batches()
    held: list[Any] = []
    rows = 0
    path = root
    for n in lengths:
        while rows < n:
            got = next(source, None)
            if got is None:
                raise DatasetError(f"{root}: data/ ends {n - rows} rows before the last episode")
            path, batch = got
            held.append(batch)
            rows += batch.num_rows
        table = pa.Table.from_batches(held) if held else None
        block = []
        for name, shape in zip(names, shapes, strict=True):
            col = table.column(name).slice(0, n).combine_chunks() if table is not None else None
            flat = np.asarray(col.flatten()) if col is not None else np.zeros(0, np.uint8)
            block.append(id_maps(flat.reshape(n, -1), shape, name=f"{path}: {name}"))
        rest = table.slice(n) if table is not None else None
        held = rest.to_batches() if rest is not None and rest.num_rows else []
        rows -= n
        yield block


def read_segmentation(
    root: str | Path, view: str, *, start: int = 0, stop: int | None = None
) -> NDArray[np.uint8]:
    """(T, H, W) uint8 instance ids of ``label.segmentation.<view>``, rows ``start..stop-1``.

    Args:
        root: Dataset root.
        view: Camera name.
        start: First dataset row.
        stop: Row after the last (default: the end).
    """
    maps = read_id_maps(root, f"{schema.SEGMENTATION_PREFIX}{view}", start=start, stop=stop)
    if maps.dtype != np.uint8:
        raise DatasetError(f"{root}: label.segmentation.{view} is {maps.dtype}, expected uint8")
    return maps
