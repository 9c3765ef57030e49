"""Throughput of ``rrs annotate`` on the demo dataset, with and without mask propagation.

Run: ``MUJOCO_GL=egl python benchmarks/bench_annotate.py [--dataset DIR] [--episodes 3]``.
Without ``--dataset`` a demo dataset (64 px, seed 0) is generated first (not timed).

- *without propagation*: the simulator segmentation passes through; the time is EE
  forward kinematics, segmentation, labels and writing DST (``modify_features``, stats).
- *with propagation*: every subtask target of every episode is seeded with its box in the
  first frame (taken from the simulator segmentation) in both cameras, and the OpenCV
  tracker replaces the segmentation (``MaskMode.TRACK``); the mean IoU of the tracked
  target masks against the simulator's is printed alongside.

Figures are frames per second of wall time for the whole command and per stage.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from annotators.annotate import AnnotateConfig, annotate
from annotators.mask_stage import MaskMode
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from dataset_tools.segmentation import read_segmentation


def _ids(root: Path, view: str) -> np.ndarray:
    return read_segmentation(root, view)


def _seeds(root: Path, views: tuple[str, ...]) -> list[dict[str, object]]:
    meta = read_rain_meta(root)
    ds = open_dataset(root)
    out = []
    for view in views:
        ids = _ids(root, view)
        for ep in range(ds.meta.total_episodes):
            first = int(ds.meta.episodes[ep]["dataset_from_index"])
            for target in sorted({s.target for s in meta.episode_subtasks(ep)}):
                m = ids[first] == meta.object_id(target)
                if not m.any():
                    continue
                ys, xs = np.nonzero(m)
                box = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]
                out.append({"episode": ep, "view": view, "frame": 0, "object": target, "box": box})
    return out


def _iou(src: Path, dst: Path, view: str) -> float:
    truth, got = _ids(src, view), _ids(dst, view)
    meta = read_rain_meta(src)
    ds = open_dataset(src)
    scores = []
    for s in meta.subtasks:
        first = int(ds.meta.episodes[s.episode]["dataset_from_index"])
        rows = slice(first + s.start, first + s.end + 1)
        a, b = truth[rows] == s.target_id, got[rows] == s.target_id
        union = (a | b).sum(axis=(1, 2))
        scores.extend(((a & b).sum(axis=(1, 2))[union > 0] / union[union > 0]).tolist())
    return float(np.mean(scores))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", type=Path, help="demo dataset (default: generate one)")
    parser.add_argument("--episodes", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        src = args.dataset
        if src is None:
            from examples.demo_data import DemoDataConfig, generate

            src = tmp / "demo"
            generate(DemoDataConfig(out=src, episodes=args.episodes, resolution=64, progress=False))
        views = ("agentview", "wrist")
        seeds = tmp / "boxes.yaml"
        seeds.write_text(yaml.safe_dump({"boxes": _seeds(src, views)}))
        runs = {
            "without propagation": AnnotateConfig(src=src, out=tmp / "a", registry="tabletop",
                                                  progress=False),
            "with propagation": AnnotateConfig(src=src, out=tmp / "b", registry="tabletop",
                                               boxes=str(seeds), mask_mode=MaskMode.TRACK,
                                               progress=False),
        }  # fmt: skip
        print(f"dataset: {src}")
        for name, cfg in runs.items():
            t0 = time.perf_counter()
            s = annotate(cfg)
            wall = time.perf_counter() - t0
            sec = s.seconds
            fps = s.frames / wall
            masks = f"{sec['masks']:.2f} s"
            if sec["masks"] > 0.05:
                masks += f" ({s.frames / sec['masks']:.0f} frames/s over {len(views)} views)"
            print(f"{name:20s}: {s.frames} frames in {wall:.2f} s = {fps:.0f} frames/s")
            print(f"  stages: open {sec['open']:.2f} s, labels {sec['labels']:.2f} s, "
                  f"masks {masks}, write {sec['write']:.2f} s")  # fmt: skip
            if cfg.mask_mode is MaskMode.TRACK:
                for view in views:
                    print(f"  {view}: mean target IoU vs simulator {_iou(src, cfg.out, view):.3f}")


if __name__ == "__main__":
    main()
