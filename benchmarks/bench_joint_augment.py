"""End to end on a joint-space recording: ``rrs annotate --boxes`` then ``rrs augment``.

What a real robot gives the toolkit: an SO-101 recording (``rrs demo-data --robot so101
--like-recording``: joint-absolute actions, two cameras, no segmentation, no subtask table),
the seed boxes a user draws on each episode's first frame (:func:`examples.sim_boxes.
first_frame_boxes`) and the tabletop registry. Each command runs as its own process, as a
user runs it, so start-up is included. Printed per command: wall time, CPU time of the
command's processes (per core: CPU seconds over the frames), frames/s of each.

    MUJOCO_GL=egl python benchmarks/bench_joint_augment.py [--episodes 4] [--resolution 64]
        [--workers 1 2] [--solver toppra auto] [--work DIR]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

os.environ.setdefault("MUJOCO_GL", "egl")


def run(cmd: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds (user + system of the children) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--resolution", type=int, default=64)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--solver", nargs="+", default=["toppra", "auto"])
    ap.add_argument("--work", type=Path, default=None, help="keep the datasets here")
    args = ap.parse_args()
    rrs = [sys.executable, "-m", "rrs.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        rec, labelled = work / "so101_recording", work / "so101_labelled"
        if not rec.exists():
            run(rrs + ["demo-data", "--robot", "so101", "--like-recording", "--out", str(rec),
                       "--episodes", str(args.episodes), "--resolution", str(args.resolution),
                       "--seed", "0", "--quiet"])  # fmt: skip
        from dataset_tools.lerobot_info import read_lerobot_info
        from examples.sim_boxes import first_frame_boxes

        frames = read_lerobot_info(rec).total_frames
        boxes = work / "boxes.yaml"
        boxes.write_text(yaml.safe_dump({"boxes": first_frame_boxes(rec)}))
        print(f"SO-101 recording: {args.episodes} episodes, {frames} frames, "
              f"{args.resolution} px; {os.cpu_count()} cores")  # fmt: skip
        print(f"{'command':44s} {'wall s':>7} {'CPU s':>7} {'frames/s':>9} {'per core':>9}")

        def row(name: str, wall: float, cpu: float) -> None:
            print(f"{name:44s} {wall:7.1f} {cpu:7.1f} {frames / wall:9.0f} {frames / cpu:9.0f}")

        for workers in args.workers:  # the last run's output is what augment reads
            wall, cpu = run(rrs + ["annotate", str(rec), "--out", str(labelled), "--registry",
                                   "tabletop", "--boxes", str(boxes), "--overwrite", "--quiet",
                                   "--workers", str(workers)])  # fmt: skip
            row(f"annotate --boxes --workers {workers} (opencv)", wall, cpu)
        for solver in args.solver:
            for workers in args.workers:
                wall, cpu = run(rrs + ["augment", str(labelled), "--out", str(work / "aug"),
                                       "--method", "rrs", "--overwrite", "--quiet",
                                       "--workers", str(workers), "--timing-solver", solver])
                row(f"augment --workers {workers} --timing-solver {solver}", wall, cpu)


if __name__ == "__main__":
    main()
