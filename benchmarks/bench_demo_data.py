"""Throughput of `rrs demo-data`: episodes per minute and frames per second at 128 and
224 pixels, with the time split between physics (+ planning), rendering and writing.

    python benchmarks/bench_demo_data.py [--episodes 3] [--resolutions 128 224]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from examples.demo_data import DemoDataConfig, generate  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--resolutions", type=int, nargs="+", default=[128, 224])
    args = parser.parse_args()
    print(f"{'px':>4} {'episodes':>8} {'frames':>7} {'ep/min':>7} {'frames/s':>8} "
          f"{'physics s':>9} {'render s':>8} {'write s':>7}")  # fmt: skip
    for res in args.resolutions:
        with tempfile.TemporaryDirectory() as tmp:
            s = generate(DemoDataConfig(out=Path(tmp) / "demo", episodes=args.episodes,
                                        seed=0, resolution=res, progress=False))  # fmt: skip
        t = s.seconds
        print(f"{res:>4} {s.episodes:>8} {s.frames:>7} {60 * s.episodes / t['total']:>7.2f} "
              f"{s.frames / t['total']:>8.1f} {t['physics']:>9.1f} {t['render']:>8.1f} "
              f"{t.get('write', 0.0):>7.1f}")  # fmt: skip
    print(f"machine: {os.cpu_count()} cores, MUJOCO_GL={os.environ['MUJOCO_GL']}")


if __name__ == "__main__":
    main()
