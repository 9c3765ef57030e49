"""Reading and writing LeRobot v3.0 datasets with lerobot's own classes (lerobot 0.4.x).

:class:`DatasetWriter` creates a dataset in a temporary sibling of its destination, always
calls ``finalize()`` (without it the parquet footers are missing and the dataset does not
load), and renames it into place only when everything succeeded, so an interrupted run
leaves nothing half-written. :func:`open_dataset` loads with the ``pyav`` video backend,
which needs no system FFmpeg.

Facts about lerobot 0.4.4 this module works around:

- lerobot computes per-dimension statistics (with 5,000-bin histograms) of every numeric
  feature at ``save_episode``: for a flat H*W segmentation map that is minutes and
  gigabytes, and meaningless for ids. :class:`DatasetWriter` therefore writes per-pixel id
  maps (``id_maps``) after ``finalize()`` with ``add_features`` and per-id statistics
  (:mod:`dataset_tools.label_columns`);
- ``LeRobotDatasetMetadata.create`` refuses an existing root, and a missing local file
  makes lerobot try the Hugging Face hub, so we check the files first.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.integrity import check_files
from dataset_tools.label_columns import LabelStream, episode_stats
from dataset_tools.output_paths import (  # noqa: F401  (re-exported: one policy for every writer)
    atomic_output_dir,
    check_output_path,
    prepare_temp,
    replace_dir,
    temp_sibling,
    write_marker,
)
from dataset_tools.schema import LabelFeature
from rrs.core._optional import require
from rrs.core.errors import DatasetError

VIDEO_BACKEND = "pyav"
#: Threads of lerobot's image writer: each episode's frames are written as PNG files (then
#: encoded into the videos) by two threads while the caller hands over the next frames.
IMAGE_WRITER_THREADS = 2


class DatasetWriter:
    """Context manager that writes a new LeRobot dataset atomically.

    Example::

        with DatasetWriter(out, fps=20, features=features) as w:
            for frames, task in episodes:
                w.add_episode(frames, task)
            write_rain_meta(w.root, meta)  # extra files go into the temporary root
        # here `out` exists, finalized; on an exception nothing is left behind

    Args:
        out: Destination directory (must not exist unless ``overwrite``).
        fps: Frame rate, Hz.
        features: lerobot feature dictionary (dtype, shape, names per key).
        repo_id: Dataset identifier stored in the metadata.
        robot_type: Robot name stored in the metadata.
        overwrite: Replace an existing ``out`` (an earlier output of ours).
        inputs: Files and folders the run reads (``out`` must not overlap them).
        id_maps: Per-pixel label features (``schema.segmentation_feature``) not in
            ``features``; every frame carries them as (H, W) arrays. Each episode's maps
            are spilled to a scratch ``.npy`` file beside the output and streamed into
            the data files after ``finalize()`` (flat uint8 columns, per-id statistics),
            so memory holds one episode's maps.
    """

    def __init__(self, out: str | Path, *, fps: int, features: dict[str, dict[str, Any]],
                 repo_id: str = "rain/dataset", robot_type: str | None = None,
                 overwrite: bool = False, inputs: Iterable[str | Path] = (),
                 id_maps: tuple[LabelFeature, ...] = ()) -> None:  # fmt: skip
        self.out = check_output_path(out, overwrite=overwrite, inputs=inputs)
        self.root = temp_sibling(self.out)
        self._args = dict(repo_id=repo_id, fps=fps, features=features, robot_type=robot_type)
        self.episodes = 0
        self.frames = 0
        self._ds: Any = None
        self._id_maps = id_maps
        self._spill = temp_sibling(self.out, "idmaps")
        self._spans: list[tuple[int, int, int]] = []
        self._map_stats: dict[int, dict[str, Any]] = {}

    def __enter__(self) -> DatasetWriter:
        lerobot_dataset = require("lerobot.datasets.lerobot_dataset")
        # lerobot encodes with SVT-AV1, which prints its configuration for every episode
        # unless told otherwise; datasets draws a progress bar per saved episode.
        os.environ.setdefault("SVT_LOG", "1")
        require("datasets").disable_progress_bars()
        self.root = prepare_temp(self.out, create=False)
        if self._id_maps:
            shutil.rmtree(self._spill, ignore_errors=True)
            self._spill.mkdir(parents=True)
        self._ds = lerobot_dataset.LeRobotDataset.create(
            root=self.root, use_videos=True, video_backend=VIDEO_BACKEND,
            image_writer_threads=IMAGE_WRITER_THREADS, **self._args,
        )  # fmt: skip
        return self

    def add_episode(self, frames: Iterable[dict[str, Any]], task: str) -> None:
        """Add one episode: ``frames`` (iterated once) are feature dicts without ``task``."""
        count = 0
        held: dict[str, list[NDArray[Any]]] = {f.name: [] for f in self._id_maps}
        for frame in frames:
            row = dict(frame)
            for f in self._id_maps:
                ids = np.asarray(row.pop(f.name, None))
                if ids.shape != f.shape:
                    raise DatasetError(
                        f"episode {self.episodes} frame {count}: {f.name} has shape "
                        f"{ids.shape}, expected {f.shape}"
                    )
                held[f.name].append(ids)
            self._ds.add_frame({**row, "task": task})
            count += 1
        if count == 0:
            raise DatasetError("refusing to write an empty episode")
        self._ds.save_episode()
        maps = {f.name: np.stack(held[f.name]) for f in self._id_maps}
        for i, f in enumerate(self._id_maps):
            np.save(self._spill / f"{self.episodes}-{i}.npy", maps[f.name])
        # their statistics now, while recording goes on, rather than all at the end
        self._map_stats[self.episodes] = {f.name: episode_stats(maps[f.name], f)
                                          for f in self._id_maps}  # fmt: skip
        self._spans.append((self.episodes, self.frames, self.frames + count))
        self.episodes += 1
        self.frames += count

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        try:
            if self._ds is not None:
                self._ds.finalize()
        finally:
            if exc_type is not None or self.episodes == 0:
                shutil.rmtree(self.root, ignore_errors=True)
                shutil.rmtree(self._spill, ignore_errors=True)
        if exc_type is not None:
            return
        if self.episodes == 0:
            raise DatasetError(f"no episode was written; {self.out} was not created")
        try:
            shutil.rmtree(self.root / "images", ignore_errors=True)  # lerobot's frame scratch
            if self._id_maps:
                self._add_id_maps()
            write_marker(self.root)
            replace_dir(self.root, self.out)
        except BaseException:
            shutil.rmtree(self.root, ignore_errors=True)
            raise

    def _add_id_maps(self) -> None:
        """Rewrite ``root`` with the spilled per-pixel maps added (and ``meta/rain`` kept)."""
        final = temp_sibling(self.out, "maps")
        shutil.rmtree(final, ignore_errors=True)
        try:
            stream = LabelStream(self.root, final, features=self._id_maps)
            for e, _, _ in self._spans:
                maps = {f.name: np.load(self._spill / f"{e}-{i}.npy")
                        for i, f in enumerate(self._id_maps)}  # fmt: skip
                stream.add_episode(e, maps, stats=self._map_stats[e])
            stream.close()
            shutil.rmtree(final / "images", ignore_errors=True)
        except BaseException:
            shutil.rmtree(final, ignore_errors=True)
            shutil.rmtree(self.root, ignore_errors=True)
            raise
        finally:
            shutil.rmtree(self._spill, ignore_errors=True)
        replace_dir(final, self.root)


def open_dataset(root: str | Path, *, episodes: list[int] | None = None) -> Any:
    """Load a local LeRobot v3.0 dataset offline with the pyav video backend.

    Raises:
        DatasetError: ``root`` is not a LeRobot dataset directory.
    """
    root = Path(root)
    info = root / "meta" / "info.json"
    if not info.is_file():
        raise DatasetError(f"{root} is not a LeRobot dataset: {info} is missing")
    check_files(root)  # a missing file would make lerobot try the Hugging Face hub
    lerobot_dataset = require("lerobot.datasets.lerobot_dataset")
    return lerobot_dataset.LeRobotDataset(
        repo_id=f"local/{root.name}", root=root, episodes=episodes, video_backend=VIDEO_BACKEND
    )
