"""Decoding the fields of ROS 2 messages the importer uses into numpy arrays.

Messages arrive as ``mcap_ros2`` decoded objects (attribute access, ``bytes`` for
``uint8[]``). Images become (H, W, 3) uint8 RGB arrays; joint states are picked by name;
poses become (7,) position (m) + quaternion (x, y, z, w). Every error names the topic and
the message's index on it.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require
from rrs.core.errors import DatasetError

#: Raw ``sensor_msgs/Image`` encodings -> (channels, channel order giving RGB). ``8UC1`` and
#: ``8UC3`` follow cv_bridge (mono and BGR).
RAW_ENCODINGS: dict[str, tuple[int, tuple[int, ...]]] = {
    "rgb8": (3, (0, 1, 2)),
    "bgr8": (3, (2, 1, 0)),
    "8UC3": (3, (2, 1, 0)),
    "rgba8": (4, (0, 1, 2)),
    "bgra8": (4, (2, 1, 0)),
    "mono8": (1, (0, 0, 0)),
    "8UC1": (1, (0, 0, 0)),
}
#: Codecs of ``sensor_msgs/CompressedImage`` (matched inside its ``format`` string).
COMPRESSED_CODECS: tuple[str, ...] = ("jpeg", "jpg", "png")

_STAMP = {0: struct.Struct(">iI"), 1: struct.Struct("<iI")}


def stamp_ns(msg: Any) -> int:
    """``header.stamp`` of a decoded message, integer nanoseconds."""
    stamp = msg.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def cdr_header_stamp_ns(data: bytes, *, topic: str, index: int) -> int:
    """``header.stamp`` read straight from a CDR payload whose first field is a Header.

    Avoids decoding a whole image just to learn its time. The payload starts with a
    4-byte encapsulation header (byte 1: 0 big-endian, 1 little-endian), then
    ``int32 sec`` and ``uint32 nanosec``.
    """
    if len(data) < 12 or data[1] not in _STAMP:
        raise DatasetError(f"{topic} message {index}: not a CDR-encoded message with a header")
    sec, nsec = _STAMP[data[1]].unpack_from(data, 4)
    return int(sec) * 1_000_000_000 + int(nsec)


def decode_image(msg: Any, *, compressed: bool, topic: str, index: int) -> NDArray[np.uint8]:
    """A ``sensor_msgs/Image`` or ``CompressedImage`` -> (H, W, 3) uint8 RGB.

    Raises:
        DatasetError: unknown encoding or codec (listing the supported ones), or a
            payload that does not match its declared size or does not decode.
    """
    if compressed:
        return _decode_compressed(msg, topic=topic, index=index)
    enc = str(msg.encoding)
    if enc not in RAW_ENCODINGS:
        raise DatasetError(
            f"{topic} message {index}: unknown image encoding {enc!r}; "
            f"supported: {', '.join(RAW_ENCODINGS)}"
        )
    ch, order = RAW_ENCODINGS[enc]
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    buf = np.frombuffer(msg.data, dtype=np.uint8)
    if step < w * ch or buf.size < h * step:
        raise DatasetError(
            f"{topic} message {index}: {enc} image {w}x{h} (step {step}) needs {h * step} "
            f"bytes, got {buf.size}"
        )
    rows = buf[: h * step].reshape(h, step)[:, : w * ch].reshape(h, w, ch)
    return np.ascontiguousarray(rows[..., list(order)])


def _decode_compressed(msg: Any, *, topic: str, index: int) -> NDArray[np.uint8]:
    fmt = str(msg.format).lower()
    if not any(c in fmt for c in COMPRESSED_CODECS) or "compresseddepth" in fmt:
        raise DatasetError(
            f"{topic} message {index}: unknown image encoding (CompressedImage format "
            f"{msg.format!r}); supported codecs: {', '.join(COMPRESSED_CODECS)}"
        )
    cv2 = require("cv2")
    bgr = cv2.imdecode(np.frombuffer(msg.data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        raise DatasetError(f"{topic} message {index}: {fmt} payload does not decode")
    return np.ascontiguousarray(bgr[..., ::-1])


def joint_positions(msg: Any, names: tuple[str, ...], *, topic: str, index: int
                    ) -> NDArray[np.float64] | None:  # fmt: skip
    """Positions of the joints ``names`` (in that order) from a ``sensor_msgs/JointState``.

    Returns ``None`` when the message lacks one of the names: a topic such as
    ``/joint_states`` often carries the arm and the gripper in separate messages.

    Raises:
        DatasetError: the message has a different number of names and positions.
    """
    have = list(msg.name)
    pos = msg.position
    if len(pos) != len(have):
        raise DatasetError(
            f"{topic} message {index}: {len(have)} joint names but {len(pos)} positions"
        )
    try:
        return np.array([pos[have.index(n)] for n in names], dtype=np.float64)
    except ValueError:  # list.index: a name is absent
        return None


def pose7(msg: Any, *, topic: str, index: int) -> NDArray[np.float64]:
    """``geometry_msgs/PoseStamped`` -> (7,) position (m) + unit quaternion (x, y, z, w).

    Raises:
        DatasetError: the quaternion is zero or not finite.
    """
    p, q = msg.pose.position, msg.pose.orientation
    out = np.array([p.x, p.y, p.z, q.x, q.y, q.z, q.w], dtype=np.float64)
    norm = float(np.linalg.norm(out[3:]))
    if not np.isfinite(out).all() or norm < 1e-6:
        raise DatasetError(f"{topic} message {index}: invalid pose {out.tolist()}")
    out[3:] /= norm
    return out
