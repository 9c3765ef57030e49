"""Throughput of `rrs import-mcap`: frames per second for a bag of 2 cameras at 30 Hz (raw
rgb8 + JPEG, textured so they compress like camera images) and joint states at 100 Hz,
with the time split between pass 1 (reading and synchronising), pass 2 alone (decoding
the images, no writing) and the whole import (including lerobot's video encoding).

    python benchmarks/bench_mcap_import.py [--seconds 10] [--size 240 320]
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

from dataset_tools.bag_reader import Bag
from dataset_tools.bag_synth import FINGER, JOINTS, SynthBag, SynthCamera, write_bag
from dataset_tools.mapping import mapping_from_dict
from dataset_tools.mcap_frames import EpisodeFrames, image_shape
from dataset_tools.mcap_import import import_mcap
from dataset_tools.mcap_plan import plan_bag


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="recording length, s")
    parser.add_argument("--size", type=int, nargs=2, default=[240, 320], help="H W, pixels")
    args = parser.parse_args()
    size = (args.size[0], args.size[1])
    spec = SynthBag(
        cameras=(
            SynthCamera("/front/image_raw", 30.0, size=size, jitter_s=0.003, texture=40),
            SynthCamera("/wrist/image/compressed", 30.0, compressed=True, size=size,
                        jitter_s=0.003, texture=40),
        ),
        duration_s=args.seconds, joint_rate_hz=100.0, joint_jitter_s=0.002,
    )  # fmt: skip
    m = mapping_from_dict({
        "fps": 30, "task": "benchmark",
        "robot": {"name": "franka_panda", "ee_frame": "panda_hand_tcp",
                  "urdf": "example-robot-data:panda_description/urdf/panda.urdf"},
        "cameras": {"front": {"topic": "/front/image_raw"},
                    "wrist": {"topic": "/wrist/image/compressed"}},
        "joints": {"topic": "/joint_states", "names": list(JOINTS)},
        "gripper": {"topic": "/joint_states", "joint": FINGER, "scale": 2.0, "open": 0.08,
                    "closed": 0.0},
    })  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        bag_path = Path(tmp) / "bench.mcap"
        t0 = time.perf_counter()
        write_bag(bag_path, spec)
        t_write = time.perf_counter() - t0
        mb = bag_path.stat().st_size / 2**20
        with Bag(bag_path) as bag:
            t0 = time.perf_counter()
            (plan,) = plan_bag(bag, m)
            t_plan = time.perf_counter() - t0
            shapes = {c.name: image_shape(bag, plan, c) for c in m.cameras}
            t0 = time.perf_counter()
            n = sum(1 for _ in EpisodeFrames(bag, plan, m, shapes))
            t_decode = time.perf_counter() - t0
        s = import_mcap([bag_path], m, out=Path(tmp) / "ds", progress=False)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"bag: {args.seconds:g} s, 2 cameras {size[1]}x{size[0]} at 30 Hz (rgb8 + JPEG), "
          f"joint states at 100 Hz: {mb:.1f} MiB, written in {t_write:.1f} s")  # fmt: skip
    print(f"{'stage':<34} {'seconds':>8} {'frames/s':>9}")
    print(f"{'pass 1: read + synchronise':<34} {t_plan:>8.2f} {n / t_plan:>9.1f}")
    print(f"{'pass 2: decode images only':<34} {t_decode:>8.2f} {n / t_decode:>9.1f}")
    print(
        f"{'import-mcap total (with encoding)':<34} {s.seconds:>8.2f} {s.frames / s.seconds:>9.1f}"
    )
    print(f"frames {s.frames}, dropped {s.dropped}; peak RSS {rss:.0f} MiB; "
          f"machine: {os.cpu_count()} cores")  # fmt: skip


if __name__ == "__main__":
    main()
