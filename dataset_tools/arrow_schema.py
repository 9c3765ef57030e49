"""The Arrow schema of a LeRobot v3 data file, from ``meta/info.json``'s features.

lerobot writes its parquet files through Hugging Face ``datasets``: every non-video feature
becomes a ``datasets`` feature (shape ``(1,)``: a ``Value``; ``(n,)``: a fixed-length
``Sequence``; 2-D to 5-D: ``Array2D`` ... ``Array5D``; ``image``: ``Image``) and the
file's Arrow schema is that ``Features`` object's, with its ``huggingface`` metadata, so
``datasets`` restores the same features when lerobot loads the file.

This is lerobot's own mapping (``lerobot.datasets.utils.get_hf_features_from_features``),
built here from ``datasets`` alone (importing lerobot's module pulls in torch and
torchvision, about 4 s, which the label writers never use), or from pyarrow alone for the
scalars, vectors and images every label is. Tests check that both give lerobot's schema,
metadata included, for every dtype and rank the toolkit writes.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from rrs.core._optional import require
from rrs.core.errors import DatasetError

_ARRAYS = {2: "Array2D", 3: "Array3D", 4: "Array4D", 5: "Array5D"}


def _hf_feature(datasets: Any, key: str, entry: Mapping[str, Any]) -> Any:
    dtype, shape = entry["dtype"], tuple(entry["shape"])
    if dtype == "image":
        return datasets.Image()
    if shape == (1,):
        return datasets.Value(dtype=dtype)
    if len(shape) == 1:
        return datasets.Sequence(length=shape[0], feature=datasets.Value(dtype=dtype))
    if len(shape) in _ARRAYS:
        return getattr(datasets, _ARRAYS[len(shape)])(shape=shape, dtype=dtype)
    raise DatasetError(f"feature {key!r}: shape {shape} has no LeRobot column type "
                       "(ranks 1 to 5, or dtype 'image' / 'video')")  # fmt: skip


def hf_features(features: Mapping[str, Mapping[str, Any]]) -> Any:
    """``datasets.Features`` of info.json's ``features`` (video features have no column)."""
    datasets = require("datasets")
    return datasets.Features({
        key: _hf_feature(datasets, key, entry)
        for key, entry in features.items() if entry["dtype"] != "video"
    })  # fmt: skip


#: ``datasets`` Value dtypes that are pyarrow type names of the same spelling.
_PLAIN = ("bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64",
          "float16", "float32", "float64", "string")  # fmt: skip


def _plain_column(pa: Any, entry: Mapping[str, Any]) -> tuple[Any, dict[str, Any]] | None:
    """(Arrow type, ``datasets`` feature dict) of a scalar, vector or image feature; None for
    the rest (arrays of rank 2 and up are ``datasets`` extension types)."""
    dtype, shape = entry["dtype"], tuple(entry["shape"])
    if dtype == "image":
        return pa.struct({"bytes": pa.binary(), "path": pa.string()}), {"_type": "Image"}
    if dtype not in _PLAIN or len(shape) != 1:
        return None
    value = pa.bool_() if dtype == "bool" else getattr(pa, dtype)()
    scalar = {"dtype": dtype, "_type": "Value"}
    if shape == (1,):
        return value, scalar
    return pa.list_(value, shape[0]), {"feature": scalar, "length": shape[0], "_type": "List"}


def _datasets_major() -> int:
    from importlib.metadata import version

    return int(version("datasets").split(".")[0])


def arrow_schema(features: Mapping[str, Mapping[str, Any]]) -> Any:
    """The ``pyarrow.Schema`` lerobot gives a data file with these features.

    Scalars, vectors and images are built with pyarrow alone, as ``datasets`` 4 builds
    them (its import costs about 0.5 s); anything else, or another ``datasets`` major
    version, goes through ``datasets`` itself.
    """
    pa = require("pyarrow")
    columns = {k: _plain_column(pa, e) for k, e in features.items() if e["dtype"] != "video"}
    if _datasets_major() != 4 or any(c is None for c in columns.values()):
        return hf_features(features).arrow_schema
    info = {"info": {"features": {k: c[1] for k, c in columns.items() if c is not None}}}
    fields = [pa.field(k, c[0]) for k, c in columns.items() if c is not None]
    return pa.schema(fields, metadata={"huggingface": json.dumps(info)})
