"""Record a MuJoCo demonstration as a ROS 2 bag (rosbag2, MCAP storage), like a real robot's.

One scripted Panda episode (``place_two``, :mod:`examples.demonstrator`: two objects on
two plates, so ``rrs augment`` has a later grasp and a later release to retarget to) is
published the way a ROS 2 driver stack records it:

- ``/joint_states`` (``sensor_msgs/JointState``) at 100 Hz from the physics: the seven arm
  joints and both finger joints, positions (rad, m) and velocities;
- ``/agentview/image_raw/compressed`` and ``/wrist/image_raw/compressed``
  (``sensor_msgs/CompressedImage``, JPEG) at 20 Hz;

written with ``rosbags`` (``metadata.yaml`` + one ``.mcap``) and nothing else: no
segmentation, no subtask table, no simulator state. Beside the bag go the mapping file of
``rrs import-mcap`` and the box seeds a user would draw on the first frame (from the
simulator's instance ids there). On one machine the same seed writes the same bytes;
across machines the physics, and so the joint states and images, differ within the
tolerances of ``docs/determinism.md`` (the test compares decoded messages)::

    python -m examples.ros2_demo_bag tests/data/ros2_demo --seed 3
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from examples import scene
from examples.demonstrator import Demonstrator, DemoStatus, Episode
from examples.sim import CAMERAS, TabletopSim
from examples.tasks import make_task, sample_layout
from rrs.core._optional import require
from rrs.core.errors import RainError

START_NS = 1_750_000_000 * 10**9
JOINT_RATE_HZ = 100
IMAGE_SIZE = 64
JPEG_QUALITY = 60  # keeps the 354-frame place_two bag (1.7 MB) under 2 MB
FAMILY = "place_two"
LATENCY_NS = 1_000_000  # log time - header stamp
JOINT_NAMES = (*scene.ARM_JOINTS, *scene.FINGER_JOINTS)
TOPICS = {cam: f"/{cam}/image_raw/compressed" for cam in CAMERAS}


class _RecordingSim(TabletopSim):
    """The tabletop sim that samples the joint states every ``1 / JOINT_RATE_HZ`` s."""

    def __init__(self) -> None:
        super().__init__()
        self.every = round(1.0 / (JOINT_RATE_HZ * self.model.opt.timestep))
        self.samples: list[tuple[int, NDArray[np.float64], NDArray[np.float64]]] = []
        self._n = 0
        self._adr = [self.model.joint(j).qposadr[0] for j in JOINT_NAMES]
        self._dof = [self.model.joint(j).dofadr[0] for j in JOINT_NAMES]

    def reset(self, layout: Any) -> None:  # noqa: D102
        super().reset(layout)
        self.samples, self._n = [], 0

    def step(self, n: int = 1) -> None:  # noqa: D102
        for _ in range(n):
            if self._n % self.every == 0:
                t_ns = round(self._n * self.model.opt.timestep * 1e9)
                self.samples.append((t_ns, self.data.qpos[self._adr].copy(),
                                     self.data.qvel[self._dof].copy()))  # fmt: skip
            super().step()
            self._n += 1


def record_episode(seed: int, *, family: str = FAMILY,
                   max_attempts: int = 5) -> tuple[Episode, _RecordingSim]:  # fmt: skip
    """One successful demonstration of ``family`` (attempts seeded like ``rrs demo-data``)."""
    sim = _RecordingSim()
    demo = Demonstrator(sim, render_size=IMAGE_SIZE)
    for attempt in range(max_attempts):
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0, attempt]))
        ep = demo.run(make_task(family, rng), sample_layout(rng))
        if ep.status is DemoStatus.SUCCESS:
            return ep, sim
    sim.close()
    raise RainError(f"seed {seed}: {max_attempts} demonstration attempts failed: {ep.reason}")


def _stamp(ts: Any, t_ns: int) -> Any:
    return ts.types["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)


def write_bag(path: Path, ep: Episode, sim: _RecordingSim) -> None:
    """Write the episode's joint states and JPEG images as a rosbag2 (MCAP) at ``path``."""
    rosbag2, typesys, cv2 = require("rosbags.rosbag2"), require("rosbags.typesys"), require("cv2")
    ts = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    js_t = ts.types["sensor_msgs/msg/JointState"]
    img_t = ts.types["sensor_msgs/msg/CompressedImage"]
    header_t = ts.types["std_msgs/msg/Header"]
    msgs: list[tuple[int, str, Any, str]] = []  # (log ns, topic, message, type)
    for t_ns, q, qd in sim.samples:
        stamp = START_NS + t_ns
        msg = js_t(header=header_t(stamp=_stamp(ts, stamp), frame_id=""), name=list(JOINT_NAMES),
                   position=q, velocity=qd, effort=np.zeros(0))  # fmt: skip
        msgs.append((stamp + LATENCY_NS, "/joint_states", msg, js_t.__msgtype__))
    period_ns = 10**9 // sim.fps
    for i, frame in enumerate(ep.frames):
        stamp = START_NS + i * period_ns
        for cam in CAMERAS:
            ok, jpg = cv2.imencode(".jpg", frame.rgb[cam][..., ::-1].copy(),
                                   [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])  # fmt: skip
            msg = img_t(header=header_t(stamp=_stamp(ts, stamp), frame_id=f"{cam}_camera"),
                        format="jpeg", data=np.frombuffer(jpg.tobytes(), np.uint8))  # fmt: skip
            msgs.append((stamp + LATENCY_NS, TOPICS[cam], msg, img_t.__msgtype__))
    msgs.sort(key=lambda m: (m[0], m[1]))
    if path.exists():
        shutil.rmtree(path)
    with rosbag2.Writer(path, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP) as w:
        conns = {topic: w.add_connection(topic, ty, typestore=ts)
                 for topic, ty in sorted({(m[1], m[3]) for m in msgs})}  # fmt: skip
        for log, topic, msg, ty in msgs:
            w.write(conns[topic], log, ts.serialize_cdr(msg, ty))


def mapping(task: str) -> dict[str, Any]:
    """The ``rrs import-mcap`` mapping of the bag."""
    return {
        "fps": 20,
        "task": task,
        "robot": {"name": "panda", "urdf": "example-robot-data:panda_description/urdf/panda.urdf",
                  "ee_frame": "panda_hand_tcp", "base_frame": "panda_link0"},
        "cameras": {cam: {"topic": TOPICS[cam]} for cam in CAMERAS},
        "reference_camera": CAMERAS[0],
        "joints": {"topic": "/joint_states", "names": list(scene.ARM_JOINTS)},
        "gripper": {"topic": "/joint_states", "joint": scene.FINGER_JOINTS[0], "scale": 2.0,
                    "open": 2 * scene.FINGER_OPEN, "closed": 2 * scene.FINGER_CLOSED},
    }  # fmt: skip


def seed_boxes(ep: Episode, names: list[str], *, min_pixels: int = 6) -> list[dict[str, Any]]:
    """Boxes ``[x0, y0, x1, y1]`` (exclusive) of each named item in frame 0 of every view."""
    ids = {name: scene.INSTANCE_IDS[name] for name in names}
    out = []
    for cam in CAMERAS:
        inst = ep.frames[0].instances[cam]
        for name, iid in ids.items():
            ys, xs = np.nonzero(inst == iid)
            if len(xs) >= min_pixels:
                box = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]
                out.append({"episode": 0, "view": cam, "frame": 0, "object": name, "box": box})
    return out


def write_demo_bag(dest: Path, *, seed: int) -> dict[str, Any]:
    """Write ``dest/bag/`` (rosbag2), ``dest/mapping.yaml``, ``dest/boxes.yaml`` and
    ``dest/truth.json`` (the demonstrator's subtask boundaries, for checking annotate).

    Returns:
        What was written: task, frames, joint-state messages, bag bytes, subtasks.
    """
    yaml = require("yaml")
    dest.mkdir(parents=True, exist_ok=True)
    ep, sim = record_episode(seed)
    try:
        write_bag(dest / "bag", ep, sim)
    finally:
        sim.close()
    task = ep.task.instruction
    items = list(dict.fromkeys(s.target for s in ep.task.subtasks))
    (dest / "mapping.yaml").write_text(yaml.safe_dump(mapping(task), sort_keys=True))
    (dest / "boxes.yaml").write_text(
        yaml.safe_dump({"boxes": seed_boxes(ep, items)}, sort_keys=False)
    )
    size = sum(p.stat().st_size for p in (dest / "bag").iterdir())
    truth = {"task": task, "frames": len(ep.frames), "joint_states": len(sim.samples),
             "bag_bytes": size, "seed": seed,
             "subtasks": [{"action_type": s.spec.action_type, "target": s.spec.target,
                           "start": s.start, "interaction_frame": s.interaction_frame,
                           "end": s.end} for s in ep.subtasks]}  # fmt: skip
    (dest / "truth.json").write_text(json.dumps(truth, indent=1, sort_keys=True) + "\n")
    return truth


def main(argv: list[str] | None = None) -> int:
    """``python -m examples.ros2_demo_bag DEST [--seed S]``."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("dest", type=Path)
    p.add_argument("--seed", type=int, default=3)
    args = p.parse_args(argv)
    print(json.dumps(write_demo_bag(args.dest, seed=args.seed), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
