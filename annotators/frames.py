"""Decoded camera frames of one episode, read with PyAV from the dataset's video files.

lerobot 0.4.4 stores several episodes per MP4 file; ``meta/episodes`` gives each episode's
``from_timestamp``/``to_timestamp`` in its file. Frame k of the episode is the decoded
frame nearest ``from_timestamp + k / fps``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.local_dataset import LocalDataset
from rrs.core._optional import require
from rrs.core.errors import DatasetError


def episode_frames(dataset: Any, episode: int, view: str, *,
                   stop: int | None = None) -> NDArray[np.uint8]:  # fmt: skip
    """RGB frames (T, H, W, 3) uint8 of camera ``view`` in ``episode``.

    Args:
        dataset: A :class:`~dataset_tools.local_dataset.LocalDataset`, or an opened
            ``LeRobotDataset`` (its root is read).
        episode: Episode index.
        view: Camera name (``observation.images.<view>``).
        stop: Only the frames before this one (``None``: every frame).
    """
    av = require("av")
    ds = dataset if isinstance(dataset, LocalDataset) else LocalDataset.open(dataset.root)
    key = f"observation.images.{view}"
    row = ds.episode(episode)
    t0 = float(row[f"videos/{key}/from_timestamp"])
    length, fps = int(row["length"]), float(ds.fps)
    length = length if stop is None else min(length, stop)
    path = ds.video_path(episode, key)
    wanted = t0 + np.arange(length) / fps
    out: NDArray[np.uint8] | None = None
    got = np.zeros(length, dtype=bool)
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        container.seek(
            int(max(t0 - 1.0 / fps, 0.0) / stream.time_base), stream=stream, backward=True
        )
        for frame in container.decode(stream):
            ts = float(frame.pts * stream.time_base)
            k = int(round((ts - t0) * fps))
            if k >= length:
                break
            if k < 0 or abs(ts - wanted[k]) > 0.5 / fps:
                continue
            img = frame.to_ndarray(format="rgb24")
            if out is None:
                out = np.empty((length, *img.shape), dtype=np.uint8)
            out[k], got[k] = img, True
    if out is None or not got.all():
        missing = np.flatnonzero(~got)[:5].tolist()
        raise DatasetError(f"{path}: episode {episode} frames {missing}... could not be decoded")
    return out
