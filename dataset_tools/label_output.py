"""Writing labels onto a dataset: SRC + label features -> a new LeRobot dataset at DST.

The one writer behind ``rrs annotate`` (per-frame labels) and ``rrs augment``
(``label.rrs.*``).

:func:`dataset_tools.label_columns.add_label_columns` does the copy (pyarrow, one data
file at a time; videos never re-encoded) and writes the statistics of what it adds.
``meta/rain/`` of SRC (scene, assets, cameras) is copied, its ``info.json``/``subtasks.json``
replaced, and an optional callback adds further files (the candidate report of ``augment``).

:func:`labelled_output` streams: the caller adds episode after episode (memory independent
of the dataset's size) and writes ``meta/rain`` at the end; :func:`write_with_labels` does
the same for labels held in full.

Everything is written into a temporary sibling of DST that is renamed when complete; SRC
is only read.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from numpy.typing import NDArray

from dataset_tools.label_columns import LabelStream, add_label_columns
from dataset_tools.lerobot_io import atomic_output_dir
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, write_rain_meta
from dataset_tools.schema import LabelFeature


def _root(source: Any) -> Path:
    return Path(source) if isinstance(source, (str, Path)) else Path(source.root)


@contextmanager
def labelled_output(
    source: Any,
    out: Path,
    *,
    features: tuple[LabelFeature, ...],
    overwrite: bool = False,
    inputs: Iterable[str | Path] = (),
) -> Iterator[LabelStream]:
    """A :class:`~dataset_tools.label_columns.LabelStream` into a temporary sibling of ``out``.

    Add every episode in data order, then write ``meta/rain`` into ``stream.root``
    (:func:`~dataset_tools.rain_meta.write_rain_meta`) before the block ends; ``out``
    appears only if the block completes.

    Args:
        source: The source dataset: a root directory or an opened ``LeRobotDataset``.
        out: Destination directory.
        features: The label features to add (or replace when SRC already has them).
        overwrite: Replace an existing ``out``.
        inputs: Further files the run read (SRC itself is always one).
    """
    src = _root(source)
    with atomic_output_dir(out, overwrite=overwrite, create=False, inputs=[src, *inputs]) as tmp:
        stream = LabelStream(src, tmp, features=features)
        yield stream
        stream.close()
        shutil.rmtree(tmp / "images", ignore_errors=True)


def write_with_labels(
    source: Any,
    out: Path,
    *,
    features: tuple[LabelFeature, ...],
    labels: dict[str, NDArray[Any]],
    episodes: list[tuple[int, int, int]],
    meta: RainMeta,
    extra: Callable[[Path], None] | None = None,
    overwrite: bool = False,
    inputs: Iterable[str | Path] = (),
) -> Path:
    """Write SRC plus ``labels`` to ``out``.

    Args:
        source: The source dataset: a root directory or an opened ``LeRobotDataset``.
        out: Destination directory.
        features: The label features to add (or replace when SRC already has them).
        labels: Feature name -> values for every row of SRC, logical shape (N, ...);
            id maps (N, H, W) for per-pixel features.
        episodes: ``(episode_index, first_row, stop_row)`` of every episode.
        meta: The ``meta/rain`` content of DST.
        extra: Writes further files into DST's ``meta/rain`` directory.
        overwrite: Replace an existing ``out``.
        inputs: Further files the run read (SRC itself is always one).

    Returns:
        The absolute path of DST.
    """
    src = _root(source)
    with atomic_output_dir(out, overwrite=overwrite, create=False, inputs=[src, *inputs]) as tmp:
        add_label_columns(src, tmp, features=features, labels=labels, episodes=episodes)
        write_rain_meta(tmp, meta)  # SRC's meta/rain (scene, assets, cameras) came with the copy
        if extra is not None:
            extra(tmp / RAIN_DIR)
        shutil.rmtree(tmp / "images", ignore_errors=True)
    return Path(out).absolute()
