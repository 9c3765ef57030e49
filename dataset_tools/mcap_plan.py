"""Planning the episodes of one bag: pass 1, episode windows, and synchronisation.

A plan holds everything but the pixels: which image message of each camera every frame
uses, the interpolated joint state + gripper, the EE pose, and how many frames were
dropped and why. Planning all bags before writing means a bad bag fails before anything
is written.
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dataset_tools.bag_reader import Extractor, Series
from dataset_tools.mapping import McapMapping
from dataset_tools.markers import Window, marker_windows
from dataset_tools.ros_msgs import joint_positions, pose7
from dataset_tools.rosbag2 import Recording
from dataset_tools.sync import NS, interpolate, interpolate_pose, nearest_within, reference_frames
from rrs.core.errors import ConfigError, DatasetError

IMAGE_TYPES = ("sensor_msgs/Image", "sensor_msgs/CompressedImage")


@dataclass(frozen=True)
class EpisodePlan:
    """One episode to write.

    Attributes:
        bag: The recording.
        window: Its time span in the bag.
        task: Task string.
        stamps_ns: (N,) time of each frame (its reference image), ns.
        images: Camera name -> (N,) index of the frame's message on the camera's topic.
        image_log_ns: Camera name -> (M,) log time of every message on its topic, ns
            (shared between a bag's episodes; locates the images in pass 2).
        state: (N, J + 1) joint positions (rad / m) in mapping order, then the gripper.
        ee_pose: (N, 7) position (m) + quaternion (x, y, z, w), or None.
        dropped: Reason -> number of frames dropped.
        pose_frame: ``header.frame_id`` of the EE pose messages ("" without them).
    """

    bag: Path
    window: Window
    task: str
    stamps_ns: NDArray[np.int64]
    images: dict[str, NDArray[np.int64]]
    image_log_ns: dict[str, NDArray[np.int64]]
    state: NDArray[np.float64]
    ee_pose: NDArray[np.float64] | None
    dropped: dict[str, int]
    pose_frame: str = ""

    @property
    def frames(self) -> int:
        """Number of frames."""
        return int(self.stamps_ns.size)

    @property
    def action(self) -> NDArray[np.float64]:
        """(N, J + 1) joint-absolute actions: action k is the state of frame k + 1 (the
        joints and gripper reached next); the last frame holds its own state."""
        return np.concatenate([self.state[1:], self.state[-1:]], axis=0)


def _extractors(m: McapMapping, seen: dict[str, set[str]]) -> dict[str, dict[str, Extractor]]:
    ex: dict[str, dict[str, Extractor]] = {}

    def joints(topic: str, names: tuple[str, ...]) -> Extractor:
        def fn(msg: object, i: int) -> object:
            seen.setdefault(topic, set()).update(msg.name)  # type: ignore[attr-defined]
            return joint_positions(msg, names, topic=topic, index=i)

        return fn

    ex.setdefault(m.joints.topic, {})["joints"] = joints(m.joints.topic, m.joints.names)
    ex.setdefault(m.gripper.topic, {})["gripper"] = joints(m.gripper.topic, (m.gripper.joint,))
    if m.ee_pose is not None:
        t = m.ee_pose.topic
        ex.setdefault(t, {})["pose"] = lambda msg, i: pose7(msg, topic=t, index=i)
        ex[t]["frame"] = lambda msg, i: str(msg.header.frame_id)
    if m.markers is not None:
        ex.setdefault(m.markers.topic, {})["text"] = lambda msg, i: str(msg.data)
    return ex


def _values(series: Series, key: str, names: tuple[str, ...], topic: str, seen: set[str],
            where: str) -> tuple[NDArray[np.int64], NDArray[np.float64]]:  # fmt: skip
    vals = series.values[key]
    keep = [i for i, v in enumerate(vals) if v is not None]
    if not keep:
        raise DatasetError(f"{where}: joint(s) {list(names)} never appear together on {topic}; "
                           f"the messages name: {sorted(seen)}")  # fmt: skip
    return series.stamps_ns[keep], np.stack([vals[i] for i in keep])


def plan_bag(bag: Recording, m: McapMapping) -> list[EpisodePlan]:
    """Pass 1 over ``bag`` and the synchronised plan of each of its episodes.

    Raises:
        DatasetError: a topic is missing (the message lists the bag's topics) or has the
            wrong type or no messages, the joints never appear, or the file is broken.
        ConfigError: the reference camera is slower than the dataset rate.
    """
    where = bag.path.name
    for cam in m.cameras:
        bag.check_topic(cam.topic, IMAGE_TYPES, f"camera {cam.name}")
    bag.check_topic(m.joints.topic, ("sensor_msgs/JointState",), "joints")
    bag.check_topic(m.gripper.topic, ("sensor_msgs/JointState",), "gripper")
    if m.ee_pose is not None:
        bag.check_topic(m.ee_pose.topic, ("geometry_msgs/PoseStamped",), "ee_pose")
    if m.markers is not None:
        bag.check_topic(m.markers.topic, ("std_msgs/String",), "markers")
    seen: dict[str, set[str]] = {}
    series = bag.read_series(header_time=m.time_source == "header",
                             image_topics=[c.topic for c in m.cameras],
                             extractors=_extractors(m, seen))  # fmt: skip
    for topic, s in series.items():
        if s.stamps_ns.size == 0 and (m.markers is None or topic != m.markers.topic):
            raise DatasetError(f"{where}: topic {topic} has no messages")
    js = _values(series[m.joints.topic], "joints", m.joints.names, m.joints.topic,
                 seen.get(m.joints.topic, set()), where)  # fmt: skip
    gr = _values(series[m.gripper.topic], "gripper", (m.gripper.joint,), m.gripper.topic,
                 seen.get(m.gripper.topic, set()), where)  # fmt: skip
    gr = (gr[0], gr[1] * m.gripper.scale)
    ref = series[m.reference.topic].stamps_ns
    if ref.size > 1 and np.median(np.diff(ref)) > 1.5 * NS / m.fps:
        raise ConfigError(f"{where}: reference camera {m.reference.name} runs at "
                          f"{NS / np.median(np.diff(ref)):.1f} Hz, slower than fps={m.fps}; "
                          "lower fps or choose another reference_camera")  # fmt: skip
    end = max(int(s.stamps_ns[-1]) for s in series.values() if s.stamps_ns.size)
    windows = [Window(int(ref[0]), end)]
    if m.markers is not None:
        mk = series[m.markers.topic]
        windows = marker_windows(mk.stamps_ns, mk.values["text"], start=m.markers.start,
                                 stop=m.markers.stop, bag_end_ns=end, where=where)  # fmt: skip
    pose, frame = None, ""
    if m.ee_pose is not None:
        s = series[m.ee_pose.topic]
        pose, frame = (s.stamps_ns, np.stack(s.values["pose"])), s.values["frame"][0]
    plans = []
    for w in windows:
        task = w.task or m.task_for(bag.path)
        if not task:
            raise ConfigError(f"{where}: no task string; set 'task' or 'tasks' in the mapping")
        plan = _sync(bag.path, w, task, m, series, js, gr, pose)
        plans.append(dataclasses.replace(plan, pose_frame=frame))
    return plans


def _sync(path: Path, w: Window, task: str, m: McapMapping, series: dict[str, Series],
          js: tuple[NDArray[np.int64], NDArray[np.float64]],
          gr: tuple[NDArray[np.int64], NDArray[np.float64]],
          pose: tuple[NDArray[np.int64], NDArray[np.float64]] | None) -> EpisodePlan:  # fmt: skip
    ref = m.reference
    period = round(NS / m.fps)
    idx, n_ref = reference_frames(series[ref.topic].stamps_ns, start_ns=w.start_ns,
                                  end_ns=w.end_ns, period_ns=period,
                                  tol_ns=round(m.tolerance(ref) * NS))  # fmt: skip
    t = series[ref.topic].stamps_ns[idx]
    dropped: Counter[str] = Counter({"reference camera": n_ref})
    keep: NDArray[np.bool_] = np.ones(t.size, bool)

    def use(ok: NDArray[np.bool_], reason: str) -> None:
        nonlocal keep
        dropped[reason] += int((keep & ~ok).sum())
        keep = keep & ok

    images = {ref.name: idx}
    for cam in m.cameras:
        if cam.name != ref.name:
            images[cam.name] = nearest_within(series[cam.topic].stamps_ns, t,
                                              round(m.tolerance(cam) * NS))  # fmt: skip
            use(images[cam.name] >= 0, f"camera {cam.name}")
    gap = round(m.joints.max_gap_s * NS)
    joints, ok = interpolate(js[0], js[1], t, gap)
    use(ok, "joint states")
    grip, ok = interpolate(gr[0], gr[1], t, gap)
    use(ok, "gripper")
    ee = None
    if pose is not None:
        ee, ok = interpolate_pose(pose[0], pose[1], t, gap)
        use(ok, "ee pose")
        ee = ee[keep]
    return EpisodePlan(
        bag=path, window=w, task=task, stamps_ns=t[keep],
        images={k: v[keep] for k, v in images.items()},
        image_log_ns={c.name: series[c.topic].log_ns for c in m.cameras},
        state=np.concatenate([joints, grip], axis=1)[keep], ee_pose=ee,
        dropped={k: v for k, v in dropped.items() if v},
    )  # fmt: skip
