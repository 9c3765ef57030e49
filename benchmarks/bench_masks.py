"""Masks and target names from seed boxes alone, against the demo's simulator segmentation.

Run: ``MUJOCO_GL=egl python benchmarks/bench_masks.py [--resolutions 64 128 224]
[--episodes 3] [--dataset-dir DIR] [--sam2-tiny] [--augment]``.

Per resolution a demo dataset (seed 0) is generated (not timed; reused from
``--dataset-dir`` when there), its segmentation removed, every object seeded by its tight
box at frame 0 (from the truth), and ``rrs annotate --boxes`` run without a registry. Printed:

- pooled mean IoU of visible-only masks over every object-frame where the simulator shows
  the object with >= 4 pixels, and per kind (grasped object, plate, drawer)
  (:mod:`examples.mask_eval`);
- frames/s of the mask stage (episode frames per second, all objects of the frame tracked);
- naming accuracy of grasp and release targets against the demo's subtask table;
- ``--augment``: label sets per frame of ``rrs augment`` on the tracked dataset (no registry,
  targets named from the masks, so no drawer-close subtask) and on the simulator-masked one
  annotated with the ``tabletop`` registry;
- ``--sam2-tiny``: frames/s of the SAM 2 tracker with a tiny random checkpoint (the wiring's
  cost; real weights are far slower per frame on CPU).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from annotators.annotate import AnnotateConfig, annotate
from annotators.source import SourceDataset
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from dataset_tools.segmentation import read_segmentation
from examples.mask_eval import mask_scores, naming_scores, seed_boxes

OBJECTS = {1: "red_cube", 2: "green_cylinder", 3: "blue_block", 4: "left_plate",
           5: "right_plate", 6: "drawer"}  # fmt: skip
VIEW = "agentview"


def _demo(root: Path, resolution: int, episodes: int) -> Path:
    from examples.demo_data import DemoDataConfig, generate

    if not (root / "meta" / "info.json").is_file():
        generate(DemoDataConfig(out=root, episodes=episodes, seed=0, resolution=resolution,
                                progress=False, overwrite=True))  # fmt: skip
    return root


def _strip(src: Path, out: Path) -> Path:
    from lerobot.datasets.dataset_tools import remove_feature

    segs = [k for k in open_dataset(src).meta.features if k.startswith("label.segmentation.")]
    remove_feature(open_dataset(src), segs, output_dir=out, repo_id="bench/no_seg")
    shutil.copytree(src / RAIN_DIR, out / RAIN_DIR)
    return out


def _sets_per_frame(src: Path, out: Path) -> float:
    from rrs.augment import AugmentConfig, augment

    augment(AugmentConfig(src=src, out=out, progress=False))
    valid = open_dataset(out).hf_dataset.select_columns(["label.rrs.valid"]).with_format("numpy")
    return float(np.asarray(valid[:]["label.rrs.valid"]).sum() / len(valid))


def _sam2_fps(frames: np.ndarray, prompts: list, tmp: Path) -> str:
    import torch

    from annotators.masks_sam2 import Sam2Tracker
    from annotators.sam2_tiny import save_tiny_checkpoint

    tracker = Sam2Tracker(save_tiny_checkpoint(tmp / "sam2_tiny", image_size=64), device="cpu")
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    tracker.track_objects(frames, prompts)
    dt = time.perf_counter() - t0
    return f"{len(frames) / dt:.1f} frames/s ({len(prompts)} objects, tiny random SAM 2, CPU)"


def run(res: int, args: argparse.Namespace, tmp: Path) -> None:
    """Benchmark one resolution and print its figures."""
    base = args.dataset_dir or tmp
    src = _demo(base / f"demo{res}", res, args.episodes)
    bare = _strip(src, tmp / f"bare{res}")
    rows, spans = [], []
    for span in SourceDataset(src).episodes:
        truth = read_segmentation(src, VIEW, start=span.start, stop=span.stop)
        rows += seed_boxes(truth, OBJECTS, episode=span.index, view=VIEW)
        spans.append((span.start, span.stop))
    boxes = tmp / f"boxes{res}.yaml"
    boxes.write_text(yaml.safe_dump({"boxes": rows}))
    out = tmp / f"tracked{res}"
    summary = annotate(AnnotateConfig(src=bare, out=out, boxes=str(boxes), progress=False))
    frames = sum(b - a for a, b in spans)
    scores = mask_scores(src, out, VIEW, OBJECTS, spans=spans)
    ok, total, bad = naming_scores(read_rain_meta(src), read_rain_meta(out))
    fps = frames / summary.seconds["masks"]
    print(f"{res:>4} px  IoU {scores.to_text()}")
    print(
        f"        opencv tracking {fps:.1f} frames/s ({len(rows) / len(spans):.0f} objects "
        f"per frame, {frames} frames)  naming {ok}/{total}" + (f"  wrong: {bad}" if bad else "")
    )
    if args.augment:
        sim = tmp / f"sim{res}"
        # simulator masks need the registry to name targets (no tracked masks to name from)
        annotate(AnnotateConfig(src=src, out=sim, registry="tabletop", progress=False))
        a_sim = _sets_per_frame(sim, tmp / f"sim_rrs{res}")
        a_trk = _sets_per_frame(out, tmp / f"trk_rrs{res}")
        print(
            f"        augment label sets/frame: tracked {a_trk:.3f}, simulator {a_sim:.3f} "
            f"({100 * a_trk / max(a_sim, 1e-9):.0f} %)"
        )
    if args.sam2_tiny and res == min(args.resolutions):
        from annotators.frames import episode_frames
        from annotators.masks import ObjectPrompt

        clip = episode_frames(open_dataset(src), 0, VIEW)
        prompts = [ObjectPrompt(OBJECTS_IDS[r["object"]], 0, tuple(r["box"]))
                   for r in rows if r["episode"] == 0]  # fmt: skip
        print(f"        sam2 tracking {_sam2_fps(clip, prompts, tmp)}")


OBJECTS_IDS = {n: i for i, n in OBJECTS.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=int, nargs="+", default=[64, 128, 224])
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--dataset-dir", type=Path, help="keep/reuse demo datasets here")
    parser.add_argument("--sam2-tiny", action="store_true", help="also time tiny SAM 2")
    parser.add_argument("--augment", action="store_true", help="also compare augment output")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp_dir:
        for res in args.resolutions:
            run(res, args, Path(tmp_dir))


if __name__ == "__main__":
    main()
