"""Throughput and memory of ``rrs augment``: the demo dataset and a large replicated one.

Prints frames/s and candidates/s (the load + synthesis stages, and end to end including the
dataset write) at 1 and 2 workers, and the peak resident memory of the run (the main
process and, separately, the largest worker). Each configuration runs in a fresh Python
process so peak memory is its own.

Datasets:

- ``demo``: ``rrs demo-data`` (3 episodes, one per task family, 64 px), annotated with the
  tabletop registry;
- ``large``: the annotated demo's longest episode (a two-object pick-and-place) replicated
  at the file level, ``--episodes`` times (default 200 x 385 frames = 77,000 frames): data
  rows re-indexed, episode metadata pointing at the same video segment, subtask rows
  copied. No rendering; lerobot loads it like any dataset.

Linear cost: frames/s on the large dataset (90x more frames) is compared with the demo's.

Usage::

    python benchmarks/bench_augment.py [--work DIR] [--episodes 200] [--skip-large]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from dataset_tools.lerobot_info import read_lerobot_info


def run_one(src: Path, out: Path, workers: int) -> dict[str, float]:
    """Augment in this process; returns the summary figures and peak memory (MiB)."""
    from rrs.augment import AugmentConfig, augment

    t0 = time.perf_counter()
    s = augment(AugmentConfig(src=src, out=out, workers=workers, overwrite=True, progress=False))
    wall = time.perf_counter() - t0
    self_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child_mib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return {
        "frames": s.frames,
        "candidates": s.candidates,
        "label_sets": s.accepted,
        "compute_s": s.seconds["load"] + s.seconds["augment"],
        "write_s": s.seconds["write"],
        "wall_s": wall,
        "frames_per_s": s.frames_per_s,
        "candidates_per_s": s.candidates_per_s,
        "end_to_end_frames_per_s": s.frames / wall,
        "peak_main_mib": self_mib,
        "peak_worker_mib": child_mib,
    }


def measure(src: Path, work: Path, workers: int) -> dict[str, float]:
    """``run_one`` in a fresh interpreter."""
    out = work / f"out_{src.name}_{workers}"
    cmd = [sys.executable, __file__, "--child", str(src), str(out), str(workers)]
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    shutil.rmtree(out, ignore_errors=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def make_demo(work: Path) -> Path:
    """The 3-episode demo dataset, annotated."""
    from annotators.annotate import AnnotateConfig, annotate
    from examples.demo_data import DemoDataConfig, generate

    demo, labelled = work / "demo", work / "demo_labelled"
    if not labelled.exists():
        generate(DemoDataConfig(out=demo, episodes=3, seed=0, resolution=64, progress=False))
        annotate(AnnotateConfig(src=demo, out=labelled, registry="tabletop", progress=False))
    return labelled


def _set(table: pa.Table, name: str, values: object) -> pa.Table:
    i = table.column_names.index(name)
    return table.set_column(i, name, pa.array(values, table.schema.field(name).type))


def replicate(src: Path, out: Path, copies: int) -> Path:
    """``src``'s longest episode ``copies`` times, at the file level (no rendering)."""
    if out.exists():
        return out
    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(src, tmp, ignore=shutil.ignore_patterns("data", "episodes"))
    data = pq.read_table(next((src / "data").rglob("*.parquet")))
    eps_path = next((src / "meta/episodes").rglob("*.parquet"))
    eps = pq.read_table(eps_path)
    lengths = np.asarray(eps.column("length"))
    e = int(np.argmax(lengths))
    n = int(lengths[e])
    rows = data.filter(pc.equal(data.column("episode_index"), e))
    parts = [
        _set(_set(rows, "episode_index", np.full(n, j)), "index", np.arange(n) + j * n)
        for j in range(copies)
    ]
    (tmp / "data/chunk-000").mkdir(parents=True)
    pq.write_table(pa.concat_tables(parts), tmp / "data/chunk-000/file-000.parquet")
    row = eps.slice(e, 1)
    meta = [
        _set(
            _set(_set(row, "episode_index", [j]), "dataset_from_index", [j * n]),
            "dataset_to_index",
            [(j + 1) * n],
        )
        for j in range(copies)
    ]
    meta = [_set(m, "data/file_index", [0]) for m in meta]
    (tmp / "meta/episodes/chunk-000").mkdir(parents=True)
    pq.write_table(pa.concat_tables(meta), tmp / "meta/episodes/chunk-000/file-000.parquet")
    info = read_lerobot_info(src).to_dict()
    info.update(total_episodes=copies, total_frames=copies * n, splits={"train": f"0:{copies}"})
    (tmp / "meta/info.json").write_text(json.dumps(info, indent=4))
    rain = json.loads((src / "meta/rain/subtasks.json").read_text())
    sub = [r for r in rain if r["episode"] == e]
    rows_out = [{**r, "episode": j} for j in range(copies) for r in sub]
    (tmp / "meta/rain/subtasks.json").write_text(json.dumps(rows_out, indent=1, sort_keys=True))
    os.replace(tmp, out)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=None, help="scratch directory (default: temp)")
    ap.add_argument("--episodes", type=int, default=200, help="episodes of the large dataset")
    ap.add_argument("--skip-large", action="store_true")
    ap.add_argument("--child", nargs=3, metavar=("SRC", "OUT", "WORKERS"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        src, out, workers = args.child
        print(json.dumps(run_one(Path(src), Path(out), int(workers))))
        return
    os.environ.setdefault("MUJOCO_GL", "egl")
    work = args.work or Path(tempfile.mkdtemp(prefix="bench_augment_"))
    work.mkdir(parents=True, exist_ok=True)
    demo = make_demo(work)
    sets = [("demo", demo)]
    if not args.skip_large:
        sets.append(("large", replicate(demo, work / f"large_{args.episodes}", args.episodes)))
    print(f"rrs augment benchmark ({os.cpu_count()} CPUs; method rrs, K = 4)")
    head = (
        f"{'dataset':8} {'workers':>7} {'frames':>7} {'cands':>8} {'sets':>6} {'frames/s':>9}"
        f" {'cands/s':>8} {'e2e f/s':>8} {'write s':>8} {'main MiB':>9} {'worker MiB':>10}"
    )
    print(head)
    results = {}
    for name, src in sets:
        for workers in (1, 2):
            r = measure(src, work, workers)
            results[(name, workers)] = r
            print(
                f"{name:8} {workers:7d} {r['frames']:7.0f} {r['candidates']:8.0f} "
                f"{r['label_sets']:6.0f} {r['frames_per_s']:9.0f} {r['candidates_per_s']:8.0f} "
                f"{r['end_to_end_frames_per_s']:8.0f} {r['write_s']:8.1f} "
                f"{r['peak_main_mib']:9.0f} {r['peak_worker_mib']:10.0f}",
                flush=True,
            )
    if ("large", 1) in results:
        for w in (1, 2):
            d, g = results[("demo", w)], results[("large", w)]
            print(
                f"linearity, {w} worker(s): {g['frames'] / d['frames']:.0f}x the frames, "
                f"{g['compute_s'] / d['compute_s']:.0f}x the compute time, "
                f"{g['wall_s'] / d['wall_s']:.0f}x the wall time"
            )


if __name__ == "__main__":
    main()
