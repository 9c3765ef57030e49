"""The Arrow schema of a LeRobot v3 data file, from ``meta/info.json``'s features.

lerobot writes its parquet files through Hugging Face ``datasets``: every non-video feature
becomes a ``datasets`` feature (shape ``(1,)``: a ``Value``; ``(n,)``: a fixed-length
``Sequence``; 2-D to 5-D: ``Array2D`` ... ``Array5D``; ``image``: ``Image``) and the
file's Arrow schema is that ``Features`` object's, with its ``huggingface`` metadata, so
``datasets`` restores the same features when lerobot loads the file.

This is lerobot's own mapping (``lerobot.datasets.utils.get_hf_features_from_features``),
built here from ``datasets`` alone: importing lerobot's module pulls in torch and
torchvision (about 4 s), which the label writers never use. A test checks that both give
the same schema, metadata included, for every dtype and rank the toolkit writes.
"""

from __future__ import annotations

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


def arrow_schema(features: Mapping[str, Mapping[str, Any]]) -> Any:
    """The ``pyarrow.Schema`` lerobot gives a data file with these features."""
    return hf_features(features).arrow_schema
