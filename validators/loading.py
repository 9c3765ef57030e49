"""A dataset as the validators read it: metadata, label columns, segmentation, the report.

Numeric columns are read from ``data/*/*.parquet`` through the contract layer
(:mod:`dataset_tools.columns`, no video decoding);
``label.rrs.*`` come back in their logical shapes (rows, K, ...). The candidate report
(``meta/rain/rrs_candidates.json``) and its summary are loaded when present.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.candidate_report import REPORT_FILE, SUMMARY_FILE, read_report
from dataset_tools.columns import read_columns
from dataset_tools.lerobot_info import LeRobotInfo, read_lerobot_info
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, Subtask, read_rain_meta
from dataset_tools.segmentation import read_segmentation, segmentation_views


@dataclass
class DatasetView:
    """What the checks look at.

    Attributes:
        root: Dataset root.
        info: ``meta/info.json``.
        meta: ``meta/rain``.
        columns: Numeric columns (rows, ...); ``label.rrs.*`` and plans/chunks reshaped to
            their logical shapes.
        segmentation: View -> (rows, H, W) uint8 instance ids.
        report: Candidate report rows as a dict of lists (None without one).
        report_doc: ``rrs_report.json`` (None without one).
        spans: Episode -> (first row, stop row).
    """

    root: Path
    info: LeRobotInfo
    meta: RainMeta
    columns: dict[str, NDArray[Any]]
    segmentation: dict[str, NDArray[np.uint8]]
    report: dict[str, list[Any]] | None
    report_doc: dict[str, Any] | None
    spans: dict[int, tuple[int, int]] = field(default_factory=dict)

    @property
    def has_rrs(self) -> bool:
        """Whether the dataset carries retarget label sets."""
        return any(k.startswith(schema.RRS_PREFIX) for k in self.info.features)

    def subtask(self, episode: int, index: int) -> Subtask | None:
        """Row ``index`` of an episode's subtask table."""
        return next((s for s in self.meta.episode_subtasks(episode) if s.index == index), None)

    def episode_rows(self, episode: int) -> slice:
        """Rows of one episode."""
        a, b = self.spans[episode]
        return slice(a, b)


def _numeric_keys(info: LeRobotInfo) -> list[str]:
    keep = {"episode_index", "frame_index", schema.ACTION, schema.STATE}
    return [
        k
        for k, f in info.features.items()
        if f.dtype not in ("video", "image", "string")
        and (k in keep or k.startswith(schema.PREFIX))
        and k != schema.SIM_STATE
        and not schema.is_id_map(k)
    ]


def load_view(root: str | Path) -> DatasetView:
    """Read a dataset for validation (raises :class:`~rrs.core.errors.DatasetError`)."""
    root = Path(root)
    info, meta = read_lerobot_info(root), read_rain_meta(root)
    cols = read_columns(root, _numeric_keys(info), [])
    for name, shape in meta.shapes.items():
        if name in cols and not schema.is_id_map(name):
            size = int(np.prod(shape))
            arr = cols[name]
            if arr.size != len(arr) * size:
                continue  # the schema check reports the mismatch
            scalar = list(shape) == [1] and not name.startswith(schema.RRS_PREFIX)
            cols[name] = arr.reshape(-1) if scalar else arr.reshape(len(arr), *shape)
    seg = {v: read_segmentation(root, v) for v in segmentation_views(info.features)}
    ep = cols["episode_index"].reshape(-1)
    starts = np.flatnonzero(np.r_[True, ep[1:] != ep[:-1]])
    stops = np.r_[starts[1:], len(ep)]
    spans = {int(ep[a]): (int(a), int(b)) for a, b in zip(starts, stops, strict=True)}
    rain = root / RAIN_DIR
    report = None
    if (rain / REPORT_FILE).is_file():
        report = read_report(rain / REPORT_FILE).cols
    doc = json.loads((rain / SUMMARY_FILE).read_text()) if (rain / SUMMARY_FILE).is_file() else None
    return DatasetView(root, info, meta, cols, seg, report, doc, spans)
