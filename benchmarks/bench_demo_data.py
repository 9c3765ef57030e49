"""Throughput of `rrs demo-data`: episodes per minute and frames per second at 128 and
224 pixels, with the time split between physics (+ planning), rendering and writing.

Episodes are recorded by ``--workers`` local processes (or Ray tasks, ``--engine ray``)
and written by the one writer in this process; physics and rendering seconds are summed
over the workers, so with several they exceed the wall time.

    python benchmarks/bench_demo_data.py [--episodes 3] [--resolutions 128 224]
        [--workers 1 2] [--engine local|ray]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from dataset_tools.engine import Engine  # noqa: E402
from examples.demo_data import DemoDataConfig, generate  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--resolutions", type=int, nargs="+", default=[128, 224])
    parser.add_argument("--workers", type=int, nargs="+", default=[1])
    parser.add_argument("--engine", default="local", choices=["local", "ray"])
    args = parser.parse_args()
    print(f"{'px':>4} {'workers':>7} {'episodes':>8} {'frames':>7} {'ep/min':>7} {'frames/s':>8} "
          f"{'physics s':>9} {'render s':>8} {'write s':>7}")  # fmt: skip
    for res in args.resolutions:
        for workers in args.workers:
            engine = Engine(kind=args.engine, workers=workers)
            with tempfile.TemporaryDirectory() as tmp:
                s = generate(DemoDataConfig(out=Path(tmp) / "demo", episodes=args.episodes,
                                            seed=0, resolution=res, progress=False,
                                            engine=engine))  # fmt: skip
            t = s.seconds
            rate = 60 * s.episodes / t["total"]
            print(f"{res:>4} {workers:>7} {s.episodes:>8} {s.frames:>7} {rate:>7.2f} "
                  f"{s.frames / t['total']:>8.1f} {t['physics']:>9.1f} {t['render']:>8.1f} "
                  f"{t.get('write', 0.0):>7.1f}")  # fmt: skip
    print(f"machine: {os.cpu_count()} cores, MUJOCO_GL={os.environ['MUJOCO_GL']}")


if __name__ == "__main__":
    main()
