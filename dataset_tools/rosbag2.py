"""A ROS 2 recording as ``ros2 bag record`` writes it: one ``.mcap`` file, or a rosbag2 folder.

A rosbag2 folder holds ``metadata.yaml`` and the recording's MCAP files, split by size or
duration and listed in order under ``rosbag2_bagfile_information.relative_file_paths``.
:func:`open_recording` takes either and returns a :class:`Recording`: the files read as one
recording, each through :class:`dataset_tools.bag_reader.Bag` (the one MCAP reader), a
message's index on its topic counted across the files.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

from dataset_tools.bag_reader import Bag, Extractor, Series, check_series
from rrs.core.errors import DatasetError
from rrs.core.yaml_file import read_yaml

__all__ = ["Recording", "open_recording", "recording_files"]

METADATA = "metadata.yaml"


def recording_files(path: str | Path) -> list[Path]:
    """The MCAP files of the recording at ``path`` (a file, or a rosbag2 folder), in order.

    Raises:
        DatasetError: A missing path, a folder without ``metadata.yaml``, a recording stored
            in another format than MCAP, or a listed file that is missing (each named).
    """
    path = Path(path)
    if not path.exists():
        raise DatasetError(f"bag {path} does not exist")
    if path.is_file():
        return [path]
    meta = path / METADATA
    if not meta.is_file():
        found = sorted(p.name for p in path.glob("*.mcap"))
        hint = f" (it holds {', '.join(found)}: pass those files)" if found else ""
        raise DatasetError(f"bag folder {path} has no {METADATA}, so it is not a rosbag2 "
                           f"recording{hint}")  # fmt: skip
    doc = read_yaml(meta)
    info = doc.get("rosbag2_bagfile_information") if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise DatasetError(f"{meta}: no rosbag2_bagfile_information mapping")
    storage = str(info.get("storage_identifier", "mcap"))
    if storage != "mcap":
        raise DatasetError(f"{meta}: the recording is stored as {storage!r}; import-mcap reads "
                           "MCAP (record with `ros2 bag record -s mcap`, or convert with "
                           "`ros2 bag convert`)")  # fmt: skip
    rel = info.get("relative_file_paths") or [f["path"] for f in info.get("files", [])]
    if not rel:
        raise DatasetError(f"{meta}: relative_file_paths lists no file")
    files = [path / str(r) for r in rel]
    missing = [f.name for f in files if not f.is_file()]
    if missing:
        raise DatasetError(f"{meta} lists {', '.join(missing)}, which {path} does not hold")
    return files


class Recording:
    """The MCAP files of one recording, read in order as one (a context manager).

    It offers what :class:`~dataset_tools.bag_reader.Bag` offers the import: ``types``,
    ``check_topic``, :meth:`read_series` and :meth:`iter_images`.
    """

    def __init__(self, files: Sequence[Path], path: Path) -> None:
        self.path = path
        self._bags: list[Bag] = []
        try:
            for f in files:
                self._bags.append(Bag(f))
        except BaseException:
            self.close()
            raise
        self.types: dict[str, str] = {}
        for bag in self._bags:
            for topic, kind in bag.types.items():
                if self.types.setdefault(topic, kind) != kind:
                    raise DatasetError(f"{self.path}: topic {topic} is {self.types[topic]} in "
                                       f"one file and {kind} in {bag.path.name}")  # fmt: skip

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        self.close()

    def close(self) -> None:
        """Close every file."""
        for bag in self._bags:
            bag.close()

    def topic_listing(self) -> str:
        """``topic (type)`` for every topic, for error messages."""
        return ", ".join(f"{t} ({ty})" for t, ty in sorted(self.types.items()))

    def check_topic(self, topic: str, types: Sequence[str], role: str) -> str:
        """The short type of ``topic``; raises listing the recording's topics if not right."""
        if topic not in self.types:
            raise DatasetError(f"{self.path.name}: topic {topic} ({role}) is not in the bag; "
                               f"it has: {self.topic_listing()}")  # fmt: skip
        if self.types[topic] not in types:
            raise DatasetError(f"{self.path.name}: topic {topic} ({role}) is "
                               f"{self.types[topic]}, expected {' or '.join(types)}")  # fmt: skip
        return self.types[topic]

    def read_series(self, *, header_time: bool, image_topics: Sequence[str],
                    extractors: dict[str, dict[str, Extractor]]) -> dict[str, Series]:  # fmt: skip
        """Pass 1 over every file in order (see :meth:`Bag.read_series`)."""
        topics = [*image_topics, *extractors]
        stamps: dict[str, list[int]] = {t: [] for t in topics}
        logs: dict[str, list[int]] = {t: [] for t in topics}
        values: dict[str, dict[str, list[Any]]] = {t: {k: [] for k in extractors.get(t, {})}
                                                   for t in topics}  # fmt: skip
        for bag in self._bags:
            present = [t for t in image_topics if t in bag.types]
            bag.read_raw(stamps, logs, values, header_time=header_time, image_topics=present,
                         extractors={t: e for t, e in extractors.items() if t in bag.types})
        return {t: check_series(self.path.name, t, stamps[t], logs[t], values[t])
                for t in topics}  # fmt: skip

    def iter_images(self, topics: Sequence[str], start_log_ns: int, end_log_ns: int,
                    first_index: dict[str, int]) -> Iterator[tuple[str, int, Any]]:  # fmt: skip
        """Pass 2 over the files in order (see :meth:`Bag.iter_images`)."""
        count = dict(first_index)
        for bag in self._bags:
            present = [t for t in topics if t in bag.types]
            for topic, _, msg in bag.iter_images(present, start_log_ns, end_log_ns, count):
                yield topic, count[topic], msg
                count[topic] += 1


def open_recording(path: str | Path) -> Recording:
    """The recording at ``path``: an ``.mcap`` file or a rosbag2 folder (split files in order)."""
    return Recording(recording_files(path), Path(path))
