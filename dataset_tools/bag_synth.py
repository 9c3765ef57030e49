"""Synthetic ROS 2 recordings with known contents, for the importer's tests and benchmark.

Every stream is a known function of time, so an import can be checked against it:
joint ``j`` is ``0.5 sin(0.4 pi t + j)`` rad, the gripper joint ``0.02 + 0.02 sin(t)`` m,
the EE position ``(0.4 + 0.05 t, 0, 0.3)`` m turning about z at 0.5 rad/s. Each image
carries its message index in four grey stripes (base-8 digits, levels 16 + 32 d), which
survive JPEG and video coding; :func:`image_index` reads it back.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from dataset_tools.ros_schemas import SCHEMA_NAMES, msgdef
from dataset_tools.sync import NS
from rrs.core._optional import require

START_NS = 1_700_000_000 * NS
JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER = "panda_finger_joint1"


@dataclass(frozen=True)
class SynthCamera:
    """A camera stream: ``compressed`` writes JPEG CompressedImage, else ``encoding`` raw."""

    topic: str
    rate_hz: float
    compressed: bool = False
    encoding: str = "rgb8"
    size: tuple[int, int] = (32, 48)  # (height, width), pixels
    jitter_s: float = 0.0
    gap_s: tuple[float, float] | None = None  # no messages in [t0, t1) s from the start
    texture: int = 0  # amplitude of per-pixel noise, so images compress like real ones


@dataclass(frozen=True)
class SynthBag:
    """What :func:`write_bag` records."""

    cameras: tuple[SynthCamera, ...]
    duration_s: float = 2.0
    joint_rate_hz: float = 100.0
    joint_jitter_s: float = 0.0
    joint_topic: str = "/joint_states"
    pose_topic: str | None = None
    marker_topic: str = "/episode"
    markers: tuple[tuple[float, str], ...] = ()  # (time s from the start, text)
    latency_s: float = 0.002  # log time - header stamp
    seed: int = 0


@dataclass
class SynthRecord:
    """Header stamps (ns) written per topic."""

    stamps: dict[str, NDArray[np.int64]] = field(default_factory=dict)


def joint_values(t_s: NDArray[np.float64]) -> NDArray[np.float64]:
    """(N, 7) arm joint positions, rad, at times ``t_s`` from the start."""
    return 0.5 * np.sin(0.4 * np.pi * t_s[:, None] + np.arange(7)[None, :])


def finger_values(t_s: NDArray[np.float64]) -> NDArray[np.float64]:
    """(N,) gripper finger joint position, m."""
    return 0.02 + 0.02 * np.sin(t_s)


def ee_poses(t_s: NDArray[np.float64]) -> NDArray[np.float64]:
    """(N, 7) EE position (m) + quaternion (x, y, z, w)."""
    pos = np.stack([0.4 + 0.05 * t_s, 0 * t_s, 0 * t_s + 0.3], axis=1)
    quat = Rotation.from_rotvec(np.outer(0.5 * t_s, [0, 0, 1])).as_quat()
    return np.concatenate([pos, quat], axis=1)


def index_image(index: int, size: tuple[int, int]) -> NDArray[np.uint8]:
    """(H, W, 3) RGB image whose four stripes encode ``index`` (< 4096)."""
    img = np.zeros((*size, 3), np.uint8)
    bounds = np.linspace(0, size[1], 5).astype(int)
    for s in range(4):
        img[:, bounds[s] : bounds[s + 1]] = 16 + 32 * ((index >> (3 * s)) & 7)
    return img


def image_index(img: NDArray[np.uint8]) -> int:
    """Inverse of :func:`index_image` for an (H, W, 3) image (tolerates coding noise)."""
    h, w = img.shape[:2]
    bounds = np.linspace(0, w, 5).astype(int)
    out = 0
    for s in range(4):
        a, b = bounds[s], bounds[s + 1]
        mid = img[h // 4 : 3 * h // 4, a + (b - a) // 4 : b - (b - a) // 4].astype(float)
        out |= int(np.clip(np.rint((mid.mean() - 16) / 32), 0, 7)) << (3 * s)
    return out


def _stamp(t_ns: int) -> dict[str, int]:
    return {"sec": t_ns // NS, "nanosec": t_ns % NS}


def _times(rate: float, duration: float, jitter: float, rng: np.random.Generator
           ) -> NDArray[np.int64]:  # fmt: skip
    t = np.arange(0.0, duration, 1.0 / rate, dtype=np.float64)
    noise = rng.uniform(-jitter, jitter, t.size) if jitter else np.zeros(t.size)
    return np.round(np.maximum(t + noise, 0.0) * NS).astype(np.int64)


def _image_msg(cam: SynthCamera, i: int, t_ns: int) -> dict[str, object]:
    rgb = index_image(i, cam.size)
    if cam.texture:
        noise = np.random.default_rng(i).integers(0, cam.texture, rgb.shape, dtype=np.uint8)
        rgb = np.minimum(rgb.astype(np.uint16) + noise, 255).astype(np.uint8)
    header = {"stamp": _stamp(t_ns), "frame_id": cam.topic.strip("/").split("/")[0]}
    if cam.compressed:
        ok, jpg = require("cv2").imencode(".jpg", rgb[..., ::-1].copy())
        return {"header": header, "format": "rgb8; jpeg compressed bgr8", "data": jpg.tobytes()}
    data = rgb if cam.encoding == "rgb8" else rgb[..., ::-1]
    h, w = cam.size
    return {
        "header": header,
        "height": h,
        "width": w,
        "encoding": cam.encoding,
        "is_bigendian": 0,
        "step": 3 * w,
        "data": np.ascontiguousarray(data).tobytes(),
    }


def write_bag(path: str | Path, spec: SynthBag) -> SynthRecord:
    """Write ``spec`` as an MCAP file at ``path``, messages in log-time order."""
    writer_mod = require("mcap_ros2.writer")
    rng = np.random.default_rng(spec.seed)
    msgs: list[tuple[int, str, str, dict[str, object]]] = []  # (log, topic, type, msg)
    rec = SynthRecord()
    lat = round(spec.latency_s * NS)
    for cam in spec.cameras:
        t = _times(cam.rate_hz, spec.duration_s, cam.jitter_s, rng)
        if cam.gap_s is not None:
            t = t[(t < cam.gap_s[0] * NS) | (t >= cam.gap_s[1] * NS)]
        rec.stamps[cam.topic] = START_NS + t
        ty = "sensor_msgs/CompressedImage" if cam.compressed else "sensor_msgs/Image"
        msgs += [(START_NS + int(x) + lat, cam.topic, ty, _image_msg(cam, i, START_NS + int(x)))
                 for i, x in enumerate(t)]  # fmt: skip
    t = _times(spec.joint_rate_hz, spec.duration_s, spec.joint_jitter_s, rng)
    rec.stamps[spec.joint_topic] = START_NS + t
    q, f = joint_values(t / NS), finger_values(t / NS)
    for x, qi, fi in zip(t.tolist(), q, f, strict=True):
        js: dict[str, object] = {"header": {"stamp": _stamp(START_NS + x), "frame_id": ""},
              "name": [*JOINTS, FINGER], "position": [*qi.tolist(), float(fi)],
              "velocity": [], "effort": []}  # fmt: skip
        msgs.append((START_NS + x + lat, spec.joint_topic, "sensor_msgs/JointState", js))
    if spec.pose_topic is not None:
        rec.stamps[spec.pose_topic] = START_NS + t
        for x, p in zip(t.tolist(), ee_poses(t / NS), strict=True):
            pose: dict[str, object] = {
                "header": {"stamp": _stamp(START_NS + x), "frame_id": "panda_link0"},
                "pose": {
                    "position": dict(zip("xyz", p[:3].tolist(), strict=True)),
                    "orientation": dict(zip("xyzw", p[3:].tolist(), strict=True)),
                },
            }
            msgs.append((START_NS + x + lat, spec.pose_topic, "geometry_msgs/PoseStamped", pose))
    for ts, text in spec.markers:
        log = START_NS + round(ts * NS)
        msgs.append((log, spec.marker_topic, "std_msgs/String", {"data": text}))
    msgs.sort(key=lambda m: m[0])
    with open(path, "wb") as fh, writer_mod.Writer(fh) as w:
        schemas = {ty: w.register_msgdef(SCHEMA_NAMES[ty], msgdef(ty)) for ty in
                   sorted({m[2] for m in msgs})}  # fmt: skip
        for log, topic, ty, msg in msgs:
            w.write_message(topic, schemas[ty], msg, log_time=log, publish_time=log)
    return rec
