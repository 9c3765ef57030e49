"""``rrs convert-v21 SRC --out DST``: a LeRobot v2.1 dataset as a new v3.0 dataset.

Most community datasets are LeRobot v2.1 (``meta/info.json`` says ``codebase_version:
v2.1``; ``meta/tasks.jsonl``, ``meta/episodes.jsonl``, one parquet and one video per
episode). The conversion is lerobot's own (``lerobot.datasets.v30.convert_dataset_v21_to_v30``:
its info, tasks, data, videos and episode-metadata steps), run offline from SRC into a
temporary sibling of DST that is renamed when complete. lerobot's ``convert_dataset`` works
in place (SRC becomes ``SRC_old``) and may download; this never writes into SRC and never
touches the network.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dataset_tools.lerobot_info import codebase_version, info_path, read_lerobot_info
from dataset_tools.output_paths import atomic_output_dir
from rrs.core._optional import require
from rrs.core.errors import DatasetError

__all__ = ["ConvertSummary", "convert_v21", "source_version"]

V21 = "v2.1"
#: What a v2.1 dataset holds besides its data and videos (the converter reads all three).
V21_FILES = ("meta/tasks.jsonl", "meta/episodes.jsonl", "meta/episodes_stats.jsonl")


@dataclass
class ConvertSummary:
    """What a conversion wrote."""

    src: str
    out: str
    episodes: int
    frames: int
    videos: list[str]
    seconds: float

    def to_text(self) -> str:
        """A one-screen summary."""
        cams = ", ".join(self.videos) or "none"
        return (f"rrs convert-v21: {self.src} (LeRobot v2.1) -> {self.out} (v3.0)\n"
                f"  episodes {self.episodes}, frames {self.frames}, video cameras: {cams}\n"
                f"  {self.seconds:.1f} s (lerobot's converter, offline; SRC unchanged)")


def source_version(src: str | Path) -> str:
    """``codebase_version`` of the dataset at ``src``; :class:`DatasetError` unless v2.1."""
    version = codebase_version(src)
    if version != V21:
        hint = " (already v3: use it as it is)" if version.startswith("v3") else ""
        raise DatasetError(f"{info_path(src)}: codebase_version {version!r}; convert-v21 reads "
                           f"LeRobot {V21} datasets{hint}")  # fmt: skip
    missing = [f for f in V21_FILES if not (Path(src) / f).is_file()]
    if missing:
        raise DatasetError(f"{src}: a v2.1 dataset needs {', '.join(missing)}")
    return version


def convert_v21(src: str | Path, out: str | Path, *, overwrite: bool = False) -> ConvertSummary:
    """Convert the LeRobot v2.1 dataset at ``src`` into a new v3.0 dataset at ``out``.

    Raises:
        DatasetError: ``src`` is not a complete v2.1 dataset.
        ConfigError: ``out`` overlaps ``src`` or exists (without ``overwrite``).
    """
    t0 = time.perf_counter()
    src = Path(src)
    source_version(src)
    conv: Any = require("lerobot.datasets.v30.convert_dataset_v21_to_v30")
    utils: Any = require("lerobot.datasets.utils")
    data_mb, video_mb = utils.DEFAULT_DATA_FILE_SIZE_IN_MB, utils.DEFAULT_VIDEO_FILE_SIZE_IN_MB
    with atomic_output_dir(out, overwrite=overwrite, inputs=[src]) as tmp:
        conv.convert_info(src, tmp, data_mb, video_mb)
        conv.convert_tasks(src, tmp)
        episodes = conv.convert_data(src, tmp, data_mb)
        videos = conv.convert_videos(src, tmp, video_mb)
        conv.convert_episodes_metadata(src, tmp, episodes, videos)
    info = read_lerobot_info(out)
    return ConvertSummary(src=str(src), out=str(Path(out).absolute()),
                          episodes=info.total_episodes, frames=info.total_frames,
                          videos=info.video_keys, seconds=time.perf_counter() - t0)  # fmt: skip
