"""Masks and target names from seed boxes alone, against the demo's simulator segmentation.

Run: ``MUJOCO_GL=egl python benchmarks/bench_masks.py [--resolutions 64 128 224]
[--episodes 3] [--dataset-dir DIR] [--sam2-tiny] [--augment]``.

Per resolution two demo datasets of the same episodes (seed 0) are generated (not timed;
reused from ``--dataset-dir`` when there): ``rrs demo-data`` (the truth: segmentation and
subtask table) and ``rrs demo-data --like-recording`` (what a recording has: no
segmentation, no objects, no subtask table, no cameras). The recording gets the boxes a
user would draw around every object on each episode's first frame, in every view
(:func:`examples.sim_boxes.first_frame_boxes`), and a camera calibration file (the
simulator's cameras, as a user's calibration would give them), and the full
``rrs annotate --boxes --cameras`` pipeline runs on it without a registry: the fixed camera
is tracked, the wrist camera masked from 3-D (:mod:`annotators.mask_propagation`). Printed:

- per view, pooled mean IoU of visible-only masks over every object-frame where the
  simulator shows the object with >= 4 pixels, and per kind (grasped object, plate, drawer)
  (:mod:`examples.mask_eval`);
- frames/s of the mask stage (episode frames per second, every object of every view);
- naming accuracy of grasp and release targets against the demo's subtask table;
- ``--augment``: label sets per frame of ``rrs augment`` with simulator masks (the demo,
  annotated with the ``tabletop`` registry) and with tracked masks (the recording, annotated
  from the boxes with the same registry), and the ratio; and from the boxes alone (no
  registry: targets named from the masks, no drawer-close subtask);
- ``--sam2-tiny``: frames/s of the SAM 2 tracker with a tiny random checkpoint (the wiring's
  cost; real weights are far slower per frame on CPU).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from annotators.annotate import AnnotateConfig, annotate
from annotators.source import SourceDataset
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from examples.mask_eval import mask_scores, naming_scores
from examples.sim_boxes import ITEMS, first_frame_boxes

VIEW = "agentview"  # the fixed camera (naming, SAM 2 timing)


def _demo(root: Path, resolution: int, episodes: int, *, like_recording: bool) -> Path:
    from examples.demo_data import DemoDataConfig, generate

    if not (root / "meta" / "info.json").is_file():
        generate(DemoDataConfig(out=root, episodes=episodes, seed=0, resolution=resolution,
                                progress=False, overwrite=True,
                                like_recording=like_recording))  # fmt: skip
    return root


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
    truth = _demo(base / f"demo{res}_e{args.episodes}", res, args.episodes, like_recording=False)
    rec = _demo(base / f"rec{res}_e{args.episodes}", res, args.episodes, like_recording=True)
    rows = first_frame_boxes(rec)
    boxes, cams = tmp / f"boxes{res}.yaml", tmp / f"cameras{res}.yaml"
    boxes.write_text(yaml.safe_dump({"boxes": rows}))
    cameras = read_rain_meta(truth).cameras
    cams.write_text(yaml.safe_dump({"cameras": cameras}))
    out = tmp / f"tracked{res}"
    summary = annotate(AnnotateConfig(src=rec, out=out, boxes=str(boxes), cameras=str(cams),
                                      progress=False))  # fmt: skip
    spans = [(s.start, s.stop) for s in SourceDataset(rec).episodes]
    frames = sum(b - a for a, b in spans)
    for view in cameras:
        scores = mask_scores(truth, out, view, ITEMS, spans=spans)
        seeded = sum(r["view"] == view for r in rows)
        how = summary.masks[view].split(" (")[0]
        print(f"{res:>4} px  {view:<9} IoU {scores.to_text()}  [{how}, {seeded} boxes]")
    ok, total, bad = naming_scores(read_rain_meta(truth), read_rain_meta(out))
    fps = frames / summary.seconds["masks"]
    print(
        f"        mask stage {fps:.1f} frames/s ({len(rows) / len(spans):.0f} boxes per "
        f"episode, {frames} frames, {len(spans)} episodes)  naming {ok}/{total} "
        f"({100 * ok / max(total, 1):.1f} %)" + (f"  wrong: {bad}" if bad else "")
    )
    if args.augment:
        sim, trk = tmp / f"sim{res}", tmp / f"trk{res}"
        annotate(AnnotateConfig(src=truth, out=sim, registry="tabletop", progress=False))
        annotate(AnnotateConfig(src=rec, out=trk, registry="tabletop", boxes=str(boxes),
                                cameras=str(cams), progress=False))  # fmt: skip
        a_sim = _sets_per_frame(sim, tmp / f"sim_rrs{res}")
        a_trk = _sets_per_frame(trk, tmp / f"trk_rrs{res}")
        a_box = _sets_per_frame(out, tmp / f"box_rrs{res}")
        print(
            f"        augment label sets/frame (tabletop registry on both): simulator masks "
            f"{a_sim:.3f}, tracked masks {a_trk:.3f} ({100 * a_trk / max(a_sim, 1e-9):.0f} %); "
            f"boxes only, no registry {a_box:.3f} ({100 * a_box / max(a_sim, 1e-9):.0f} %)"
        )
    if args.sam2_tiny and res == min(args.resolutions):
        from annotators.frames import episode_frames
        from annotators.masks import ObjectPrompt

        ids = {n: i for i, n in read_rain_meta(out).objects.items()}
        clip = episode_frames(open_dataset(rec), 0, VIEW)
        prompts = [ObjectPrompt(ids[r["object"]], 0, tuple(r["box"]))
                   for r in rows if r["episode"] == 0 and r["view"] == VIEW]  # fmt: skip
        print(f"        sam2 tracking {_sam2_fps(clip, prompts, tmp)}")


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
