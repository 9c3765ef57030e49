"""Peak memory and throughput of annotate and augment as datasets grow, locally and on Ray.

Datasets are the demo's longest episode (a two-object pick-and-place, 385 frames at 64 px)
replicated at the file level (``bench_augment.replicate``: no rendering, lerobot loads it
like any dataset) up to each size. Every measurement runs in a fresh interpreter with its
data segment capped (``--cap-gib``, default 16 GiB), so a run that would exhaust the machine
fails with a MemoryError instead of waking the OOM killer.

``write`` / ``write-lerobot`` time the write stage alone (annotate's label features,
replaced by random values of the same shapes) with this toolkit's pyarrow writer and with
lerobot's ``remove_feature`` + ``add_features``, the path it replaced.

Printed per stage, engine and size: frames, wall time, frames/s, and peak resident memory
of the driver (``getrusage``) and of the largest worker (2 local worker processes, or the
Ray workers of a 2-CPU local instance, sampled every 50 ms).

``--max-retargets N`` caps the candidates each augment episode retargets at N (the rest
are reported as ``bench_cap`` rejections): the label columns written are the same size,
only the retarget work (and the number of label sets) shrinks, so a 300k-frame run fits
a shared 2-core machine. Every line it affects says ``cap N``; frames/s with a cap is not
augment's throughput.

Usage::

    MUJOCO_GL=egl python benchmarks/bench_scale.py [--work DIR] [--sizes 30000 100000 300000]
        [--annotate-sizes 30000 100000] [--ray-size 30000] [--write-sizes ...]
        [--max-retargets N]
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from bench_augment import make_demo, replicate

EPISODE_FRAMES = 385  # the replicated episode's length (demo seed 0, place_two)


def _worker_peak(stop: threading.Event, peak: list[float]) -> None:
    """Largest RSS (MiB) of a worker: a spawned local worker or a Ray worker (``ray::``).

    Sampled every 50 ms: ``getrusage(RUSAGE_CHILDREN)`` would report the driver's own
    size for spawned children (the fork before their exec counts).
    """
    import psutil

    me = psutil.Process()
    while not stop.is_set():
        for proc in me.children(recursive=True):  # this run's processes only
            try:
                cmd = " ".join(proc.cmdline())
                if cmd.startswith("ray::") or "spawn_main" in cmd:
                    peak[0] = max(peak[0], proc.memory_info().rss / 2**20)
            except psutil.Error:  # it ended between the listing and the reading
                continue
        time.sleep(0.05)


def capped_episode(cap: int, ep: Any, settings: Any) -> Any:
    """``augment_episode`` retargeting at most ``cap`` candidates (the rest: ``bench_cap``)."""
    import rrs.augment.episode as episode

    real = episode._try
    tried = [0]

    def _try(*args: Any) -> Any:
        tried[0] += 1
        if tried[0] > cap:
            return None, "bench_cap", f"benchmark cap of {cap} retargets per episode"
        return real(*args)

    episode._try = _try
    try:
        return episode.augment_episode(ep, settings)
    finally:
        episode._try = real


def child(stage: str, src: Path, out: Path, engine: str, cap_gib: float,
          max_retargets: int) -> dict[str, float]:  # fmt: skip
    """One run in this (fresh) process; figures as a dict."""
    cap = int(cap_gib * 2**30)
    resource.setrlimit(resource.RLIMIT_DATA, (cap, cap))
    stop, worker_peak = threading.Event(), [0.0]
    sampler = threading.Thread(target=_worker_peak, args=(stop, worker_peak), daemon=True)
    sampler.start()
    t0 = time.perf_counter()
    if stage in ("write", "write-lerobot"):
        frames = _write(src, out, lerobot=stage == "write-lerobot")
    elif stage == "augment":
        import rrs.augment.pipeline as pipeline
        from rrs.augment import AugmentConfig, augment

        if max_retargets > 0:
            pipeline.augment_episode = functools.partial(capped_episode, max_retargets)
        s = augment(AugmentConfig(src=src, out=out, engine=engine, workers=2, progress=False))
        frames = s.frames
    else:
        from annotators.annotate import AnnotateConfig, annotate
        from dataset_tools.engine import Engine

        a = annotate(AnnotateConfig(src=src, out=out, registry="tabletop", progress=False,
                                    engine=Engine(kind=engine, workers=2)))  # fmt: skip
        frames = a.frames
    wall = time.perf_counter() - t0
    stop.set()
    return {
        "frames": frames,
        "wall_s": wall,
        "frames_per_s": frames / wall,
        "driver_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "worker_mib": worker_peak[0],
    }


def _write(src: Path, out: Path, *, lerobot: bool) -> int:
    """The write stage alone: annotate's label features, replaced with random values."""
    import numpy as np

    from dataset_tools import schema
    from dataset_tools.lerobot_info import read_lerobot_info
    from dataset_tools.parquet_labels import write_label_columns

    n = read_lerobot_info(src).total_frames
    feats = schema.frame_label_features(7)
    rng = np.random.default_rng(0)
    cols = {f.name: rng.normal(size=(n, f.size)).astype(f.dtype).squeeze() for f in feats}
    infos = {f.name: f.lerobot_info() for f in feats}
    if not lerobot:
        write_label_columns(src, out, infos=infos, columns=cols)
        return n
    from lerobot.datasets import dataset_tools as tools

    from dataset_tools.lerobot_io import open_dataset

    stage = out.with_name(out.name + "-stage")
    tools.remove_feature(open_dataset(src), list(cols), output_dir=stage)
    objects = {}
    for k, v in cols.items():
        col = v if v.ndim == 1 else np.empty(n, dtype=object)
        if v.ndim > 1:
            col[:] = list(v)
        objects[k] = (col, infos[k])
    tools.add_features(open_dataset(stage), objects, output_dir=out)
    subprocess.run(["rm", "-rf", str(stage)], check=False)
    return n


def measure(stage: str, src: Path, work: Path, engine: str, cap_gib: float,
            max_retargets: int) -> str:  # fmt: skip
    out = work / f"out_{stage}_{src.name}_{engine}"
    cap = max_retargets if stage == "augment" else 0
    cmd = [sys.executable, __file__, "--child", stage, str(src), str(out), engine, str(cap_gib),
           str(cap)]  # fmt: skip
    res = subprocess.run(cmd, capture_output=True, text=True)
    subprocess.run(["rm", "-rf", str(out)], check=False)
    if res.returncode != 0:
        last = (res.stderr.strip().splitlines() or ["?"])[-1]
        return f"{stage:8} {engine:6} {src.name:>16}  failed: {last[:90]}"
    r = json.loads(res.stdout.strip().splitlines()[-1])
    return (
        f"{stage:8} {engine:6} {r['frames']:9.0f} {r['wall_s']:8.1f} {r['frames_per_s']:9.0f}"
        f" {r['driver_mib']:10.0f} {r['worker_mib']:10.0f}" + (f"  cap {cap}" if cap else "")
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=None, help="scratch directory (default: temp)")
    ap.add_argument("--sizes", type=int, nargs="*", default=[30_000, 100_000, 300_000])
    ap.add_argument("--annotate-sizes", type=int, nargs="*", default=[30_000, 100_000])
    ap.add_argument("--ray-size", type=int, default=30_000, help="size also run on Ray")
    ap.add_argument(
        "--write-sizes",
        type=int,
        nargs="*",
        default=[30_000, 100_000],
        help="sizes of the write-stage comparison (pyarrow vs lerobot add_features)",
    )
    ap.add_argument("--cap-gib", type=float, default=16.0, help="data-segment cap per run")
    ap.add_argument("--max-retargets", type=int, default=0,
                    help="augment: retarget at most N candidates per episode (0: no cap)")
    ap.add_argument("--child", nargs=6, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        stage, src, out, engine, cap, retargets = args.child
        print(json.dumps(child(stage, Path(src), Path(out), engine, float(cap), int(retargets))))
        return
    os.environ.setdefault("MUJOCO_GL", "egl")
    work = args.work or Path(tempfile.mkdtemp(prefix="bench_scale_"))
    work.mkdir(parents=True, exist_ok=True)
    labelled = make_demo(work)
    demo = work / "demo"
    print(f"scale benchmark ({os.cpu_count()} CPUs; 2 workers; {args.cap_gib:g} GiB cap per run)")
    print(f"{'stage':8} {'engine':6} {'frames':>9} {'wall s':>8} {'frames/s':>9}"
          f" {'driver MiB':>10} {'worker MiB':>10}")  # fmt: skip
    runs = [("augment", labelled, n) for n in args.sizes]
    runs += [("annotate", demo, n) for n in args.annotate_sizes]
    runs += [(w, labelled, n) for n in args.write_sizes for w in ("write", "write-lerobot")]
    for stage, base, n in runs:
        copies = max(1, round(n / EPISODE_FRAMES))
        src = replicate(base, work / f"{base.name}_x{copies}", copies)
        engines = ["local", "ray"] if n == args.ray_size else ["local"]
        for engine in engines:
            if stage.startswith("write") and engine == "ray":
                continue  # the write stage runs in one process
            print(measure(stage, src, work, engine, args.cap_gib, args.max_retargets), flush=True)


if __name__ == "__main__":
    main()
