"""Shards: one episode range's labels and report on disk, and the merge that joins them.

``rrs augment SRC --shard I/N`` writes a shard directory (atomically) with
``shard.json`` (source fingerprint, settings, episodes), ``labels.npz`` (each
``label.rrs.*`` feature over the shard's rows) and ``rrs_candidates.json``. ``rrs
augment SRC --merge SHARD...`` checks that the shards come from the same source with the
same settings and cover every episode exactly once, then writes DST through the same
writer as an unsharded run: the result is byte-identical to ``rrs augment SRC``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.candidate_report import REPORT_FILE, CandidateRows, read_report
from dataset_tools.columns import data_files
from dataset_tools.lerobot_io import atomic_output_dir
from dataset_tools.rain_meta import RAIN_DIR
from rrs.core.errors import DatasetError

MANIFEST = "shard.json"
LABELS = "labels.npz"
FORMAT = "rrs-augment-shard/1"


@dataclass
class Block:
    """Consecutive episodes' results: labels over their rows, and report rows.

    Attributes:
        episodes: Episode indices, in row order.
        labels: Feature name -> values (rows, *shape).
        rows: Report rows.
    """

    episodes: list[int]
    labels: dict[str, NDArray[Any]]
    rows: CandidateRows


def source_fingerprint(root: Path) -> str:
    """SHA-256 of the source's metadata and data-file sizes (cheap, content-sensitive)."""
    h = hashlib.sha256()
    for rel in ("meta/info.json", f"{RAIN_DIR}/info.json", f"{RAIN_DIR}/subtasks.json"):
        p = Path(root) / rel
        h.update(rel.encode() + (p.read_bytes() if p.is_file() else b""))
    for f in data_files(root):
        h.update(f"{f.relative_to(root)}:{f.stat().st_size}".encode())
    return h.hexdigest()


def write_shard(out: Path, block: Block, manifest: dict[str, Any], *, overwrite: bool,
                inputs: Sequence[Path] = ()) -> Path:  # fmt: skip
    """Write a shard directory atomically; ``manifest`` gets the episodes added."""
    with atomic_output_dir(out, overwrite=overwrite, inputs=inputs) as tmp:
        doc = {**manifest, "format": FORMAT, "episodes": block.episodes}
        (tmp / MANIFEST).write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
        savez: Callable[..., None] = np.savez  # numpy's stub types **kwds as bool
        savez(tmp / LABELS, **block.labels)
        block.rows.write(tmp / REPORT_FILE)
    return Path(out).absolute()


def read_shards(
    dirs: list[Path], *, fingerprint: str, settings: dict[str, Any], episodes: list[int]
) -> Block:
    """Join shards into one block covering ``episodes`` (in that order).

    Raises:
        DatasetError: A shard is missing or malformed, comes from another source or other
            settings, or the shards do not cover every episode exactly once.
    """
    parts = []
    for d in dirs:
        path = Path(d) / MANIFEST
        if not path.is_file():
            raise DatasetError(f"{d} is not an rrs augment shard: {path} is missing")
        doc = json.loads(path.read_text())
        if doc.get("format") != FORMAT:
            raise DatasetError(f"{path}: format {doc.get('format')!r}, expected {FORMAT!r}")
        if doc.get("source") != fingerprint:
            raise DatasetError(f"{d} was made from another source (fingerprint differs)")
        if doc.get("settings") != settings:
            raise DatasetError(f"{d} was made with other settings: {doc.get('settings')}")
        parts.append((doc["episodes"], Path(d)))
    parts.sort(key=lambda p: p[0][0] if p[0] else -1)
    covered = [e for eps, _ in parts for e in eps]
    if covered != list(episodes):
        missing = sorted(set(episodes) - set(covered))
        dup = sorted({e for e in covered if covered.count(e) > 1})
        raise DatasetError(
            f"shards do not cover every episode once: missing {missing[:10]}, duplicated {dup[:10]}"
        )
    labels: dict[str, list[NDArray[Any]]] = {}
    rows = CandidateRows()
    for _, d in parts:
        with np.load(d / LABELS) as z:
            for k in z.files:
                labels.setdefault(k, []).append(z[k])
        rows.extend(read_report(d / REPORT_FILE))
    return Block(covered, {k: np.concatenate(v) for k, v in labels.items()}, rows)
