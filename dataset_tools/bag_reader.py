"""Reading a ROS 2 MCAP recording in two passes, with clear errors for broken files.

Pass 1 (:meth:`Bag.read_raw`) reads every small message (joint states, poses, markers)
and only the header stamp of each image; pass 2 (:meth:`Bag.iter_images`) decodes the
images an episode uses, seeking to its time window. A recording of several files (a
rosbag2 folder) reads its files in order through :class:`dataset_tools.rosbag2.Recording`.
Messages are read in file order; each topic must be sorted in time there (``ros2 bag
record`` writes them so), which makes a message's index on its topic the same in both passes.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.ros_msgs import cdr_header_stamp_ns, stamp_ns
from dataset_tools.ros_schemas import short_type
from rrs.core._optional import require
from rrs.core.errors import DatasetError

MCAP_MAGIC = b"\x89MCAP0\r\n"
#: (decoded message, index on its topic) -> value stored in a :class:`Series`.
Extractor = Callable[[Any, int], Any]


@dataclass
class Series:
    """One topic's messages from pass 1: times (ns) and, when extracted, values."""

    stamps_ns: NDArray[np.int64]
    log_ns: NDArray[np.int64]
    values: dict[str, list[Any]] = field(default_factory=dict)


class Bag:
    """An open MCAP file (context manager) with its topics and types.

    Raises:
        DatasetError: the file is not MCAP, is truncated (no footer: the recording was
            interrupted; ``mcap recover`` repairs such files) or has no summary section.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise DatasetError(f"bag {self.path} does not exist")
        self._f: IO[bytes] = self.path.open("rb")
        ok = False
        try:
            summary = self._summary()
            ok = True
        finally:
            if not ok:
                self.close()
        schemas = summary.schemas
        self.types: dict[str, str] = {
            ch.topic: short_type(schemas[ch.schema_id].name) if ch.schema_id in schemas else "?"
            for ch in summary.channels.values()
        }
        self._factory = require("mcap_ros2.decoder").DecoderFactory()
        self._decoders: dict[int, Callable[[bytes], Any]] = {}

    def _summary(self) -> Any:
        size = self.path.stat().st_size
        head = self._f.read(8)
        self._f.seek(max(size - 8, 0))
        tail = self._f.read(8) if size >= 16 else b""
        if head != MCAP_MAGIC:
            raise DatasetError(f"{self.path} is not an MCAP file (bad magic {head!r})")
        if tail != MCAP_MAGIC:
            raise DatasetError(
                f"{self.path} is truncated: it has no MCAP footer (the recording was "
                "interrupted?); repair it with `mcap recover`"
            )
        self._f.seek(0)
        self._reader = require("mcap.reader").make_reader(self._f)
        with self._errors("summary"):
            summary = self._reader.get_summary()
        if summary is None:
            raise DatasetError(f"{self.path} has no summary section; re-index it with "
                               "`mcap recover`")  # fmt: skip
        return summary

    def __enter__(self) -> Bag:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        self.close()

    def close(self) -> None:
        """Close the file."""
        self._f.close()

    def _errors(self, what: str) -> _ReadErrors:
        return _ReadErrors(self.path, what)

    def _decode(self, schema: Any, channel: Any, message: Any) -> Any:
        dec = self._decoders.get(channel.id)
        if dec is None:
            dec = self._factory.decoder_for(channel.message_encoding, schema)
            if dec is None:
                raise DatasetError(f"{self.path.name}: topic {channel.topic} is not CDR/ros2msg")
            self._decoders[channel.id] = dec
        return dec(message.data)

    def read_raw(self, stamps: dict[str, list[int]], logs: dict[str, list[int]],
                 values: dict[str, dict[str, list[Any]]], *, header_time: bool,
                 image_topics: Sequence[str],
                 extractors: dict[str, dict[str, Extractor]]) -> None:  # fmt: skip
        """Pass 1 over this file: append every message's time and extracted values.

        The lists are the recording's (a message's index on its topic continues from the
        files before); :func:`check_series` turns them into :class:`Series`.

        Args:
            stamps: Per topic, the times to append to (header stamps or log times, ns).
            logs: Per topic, the log times to append to (ns).
            values: Per decoded topic and extractor, the values to append to.
            header_time: Use ``header.stamp`` (else the log time) of messages with a header.
            image_topics: Topics whose header stamp is read without decoding.
            extractors: Per decoded topic, named functions of (message, index).

        Raises:
            DatasetError: The file is corrupt, or an image header cannot be read.
        """
        topics = [*image_topics, *extractors]
        with self._errors("messages"):
            for schema, channel, msg in self._reader.iter_messages(topics, log_time_order=False):
                t, i = channel.topic, len(logs[channel.topic])
                logs[t].append(msg.log_time)
                if t in extractors:
                    decoded = self._decode(schema, channel, msg)
                    has_header = hasattr(decoded, "header")
                    stamps[t].append(stamp_ns(decoded) if header_time and has_header
                                     else msg.log_time)  # fmt: skip
                    for key, fn in extractors[t].items():
                        values[t][key].append(fn(decoded, i))
                else:
                    stamps[t].append(cdr_header_stamp_ns(msg.data, topic=t, index=i)
                                     if header_time else msg.log_time)  # fmt: skip

    def iter_images(self, topics: Sequence[str], start_log_ns: int, end_log_ns: int,
                    first_index: dict[str, int]) -> Iterator[tuple[str, int, Any]]:  # fmt: skip
        """Pass 2: decoded messages of ``topics`` logged in [start, end], with their index.

        ``first_index[topic]`` is the index of the topic's first message logged at or after
        ``start_log_ns`` (from pass 1's log times).
        """
        count = dict(first_index)
        with self._errors("images"):
            for schema, channel, msg in self._reader.iter_messages(
                topics, log_time_order=False, starting_at=start_log_ns,
                ending_before=end_log_ns + 1):  # fmt: skip
                i = count[channel.topic]
                count[channel.topic] += 1
                yield channel.topic, i, self._decode(schema, channel, msg)


def check_series(name: str, topic: str, stamps: list[int], logs: list[int],
                 values: dict[str, list[Any]]) -> Series:  # fmt: skip
    """One topic's pass-1 lists as a :class:`Series`, checked.

    Raises:
        DatasetError: The topic is not sorted in time (``name`` is the recording's), or all
            its header stamps are zero.
    """
    s = Series(np.asarray(stamps, np.int64), np.asarray(logs, np.int64), values)
    for what, arr in (("log time", s.log_ns), ("header stamp", s.stamps_ns)):
        bad = np.flatnonzero(np.diff(arr) < 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise DatasetError(
                f"{name}: topic {topic} is unsorted: message {i} has {what} "
                f"{arr[i]} ns, before message {i - 1} ({arr[i - 1]} ns)")  # fmt: skip
    if s.stamps_ns.size and not s.stamps_ns.any():
        raise DatasetError(f"{name}: topic {topic} has zero header stamps; "
                           "set time_source: log in the mapping")  # fmt: skip
    return s


class _ReadErrors:
    """Turns the MCAP and decompression libraries' errors into :class:`DatasetError`."""

    def __init__(self, path: Path, what: str) -> None:
        self.path, self.what = path, what

    def __enter__(self) -> None:
        return None

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        if exc is None or not isinstance(exc, _read_error_types()):
            return
        raise DatasetError(f"{self.path}: corrupt MCAP ({self.what}): "
                           f"{type(exc).__name__}: {exc}") from exc  # fmt: skip


def _read_error_types() -> tuple[type[BaseException], ...]:
    errs: list[type[BaseException]] = [require("mcap.exceptions").McapError, struct.error,
                                       EOFError]  # fmt: skip
    zstd = require("zstandard")
    errs.append(zstd.ZstdError)
    errs.append(require("mcap_ros2.decoder").McapROS2DecodeError)
    return tuple(errs)
