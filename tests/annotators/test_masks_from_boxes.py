"""The demo written like a recording (no segmentation, objects or subtask table), annotated
from boxes at frame 0 only, against the simulator's own segmentation and subtasks."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from annotators.annotate import AnnotateConfig, annotate
from annotators.source import SourceDataset
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta, write_rain_meta
from dataset_tools.segmentation import read_id_maps, read_segmentation
from examples.mask_eval import mask_scores, naming_scores, seed_boxes
from examples.scene import INSTANCE_IDS
from examples.sim_boxes import ITEMS

OBJECTS = {INSTANCE_IDS[n]: n for n in ITEMS}


def _valid_per_frame(root: Path) -> float:
    valid = open_dataset(root).hf_dataset.select_columns(["label.rrs.valid"]).with_format("numpy")
    return float(np.asarray(valid[:]["label.rrs.valid"]).sum() / len(valid))


@pytest.fixture(scope="module")
def recording(demo_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``demo_dataset`` as a recording has it, and the frame-0 boxes beside it."""
    from lerobot.datasets.dataset_tools import remove_feature

    tmp = tmp_path_factory.mktemp("from_boxes")
    bare = tmp / "no_seg"
    segs = ["label.segmentation.agentview", "label.segmentation.wrist"]
    remove_feature(open_dataset(demo_dataset), segs, output_dir=bare, repo_id="test/no_seg")
    shutil.copytree(demo_dataset / RAIN_DIR, bare / RAIN_DIR)
    meta = dataclasses.replace(read_rain_meta(demo_dataset), objects={}, subtasks=[])
    write_rain_meta(bare, dataclasses.replace(meta, shapes={}, cameras={}))
    rows = []
    for span in SourceDataset(demo_dataset).episodes:
        truth = read_segmentation(demo_dataset, "agentview", start=span.start, stop=span.stop)
        rows += seed_boxes(truth, OBJECTS, episode=span.index, view="agentview")
    (tmp / "boxes.yaml").write_text(yaml.safe_dump({"boxes": rows}))
    return bare


def _both_views_boxes(demo_dataset: Path, recording: Path, out: Path) -> Path:
    """The recording's agentview boxes plus the wrist's at frame 0, written to ``out``."""
    rows = yaml.safe_load((recording.parent / "boxes.yaml").read_text())["boxes"]
    for span in SourceDataset(demo_dataset).episodes:
        truth = read_segmentation(demo_dataset, "wrist", start=span.start, stop=span.stop)
        rows += seed_boxes(truth, OBJECTS, episode=span.index, view="wrist")
    out.write_text(yaml.safe_dump({"boxes": rows}))
    return out


@pytest.fixture(scope="module")
def from_boxes(demo_dataset: Path, recording: Path) -> Path:
    """The recording annotated by ``rrs annotate`` from boxes at frame 0 of both views and
    a calibration file with the simulator's cameras (no registry): the agentview is
    tracked, the wrist masked from 3-D."""
    from rrs.cli import main

    out = recording.parent / "labelled"
    boxes = _both_views_boxes(demo_dataset, recording, recording.parent / "both_boxes.yaml")
    cams = recording.parent / "cameras.yaml"
    cams.write_text(yaml.safe_dump({"cameras": read_rain_meta(demo_dataset).cameras}))
    assert main(["annotate", str(recording), "--out", str(out), "--boxes", str(boxes),
                 "--cameras", str(cams), "--quiet"]) == 0  # fmt: skip
    return out


@pytest.mark.slow
def test_tracked_masks_reach_iou_07_at_64_px(demo_dataset: Path, from_boxes: Path) -> None:
    spans = [(s.start, s.stop) for s in SourceDataset(demo_dataset).episodes]
    scores = mask_scores(demo_dataset, from_boxes, "agentview", ITEMS, spans=spans)
    assert scores.pooled >= 0.7, scores.to_text()  # issue target 0.6; 0.774 measured
    assert set(scores.by_kind) == {"object", "plate", "drawer"}
    assert min(np.mean(v) for v in scores.by_kind.values()) >= 0.55, scores.to_text()


@pytest.mark.slow
def test_targets_are_named_from_the_masks(demo_dataset: Path, from_boxes: Path) -> None:
    ok, total, bad = naming_scores(read_rain_meta(demo_dataset), read_rain_meta(from_boxes))
    assert total >= 6 and ok >= 0.95 * total, bad
    subtasks = read_rain_meta(from_boxes).subtasks
    released = [s for s in subtasks if s.action_type == "release"]
    assert released and all(s.held_object for s in released)  # the grasped object is held


@pytest.mark.slow
def test_per_object_masks_are_stored_and_cover_the_id_maps(from_boxes: Path) -> None:
    for view in ("agentview", "wrist"):  # tracked, and masked from 3-D
        ids = read_segmentation(from_boxes, view)
        bits = read_id_maps(from_boxes, f"label.object_masks.{view}")
        assert bits.dtype == np.uint16 and bits.shape == ids.shape
        for oid in read_rain_meta(from_boxes).objects:
            own = (bits >> np.uint16(oid - 1)) & 1 > 0
            assert own[ids == oid].all()  # the map shows an object only inside its mask


@pytest.mark.slow
def test_augment_from_tracked_masks_keeps_the_label_sets(recording: Path, augmented: Path,
                                                         tmp_path: Path) -> None:  # fmt: skip
    """Same registry as ``augmented`` (the simulator's masks): >= 80 % of its label sets."""
    from rrs.augment import AugmentConfig, augment

    boxes = recording.parent / "boxes.yaml"
    annotate(AnnotateConfig(src=recording, out=tmp_path / "lab", registry="tabletop",
                            boxes=str(boxes), progress=False))  # fmt: skip
    augment(AugmentConfig(src=tmp_path / "lab", out=tmp_path / "rrs", progress=False))
    sim, tracked = _valid_per_frame(augmented), _valid_per_frame(tmp_path / "rrs")
    assert sim > 0 and tracked >= 0.8 * sim, (tracked, sim)


@pytest.mark.slow
def test_a_wrist_camera_nothing_can_track_is_rgb_only_and_trains_and_evaluates(
    demo_dataset: Path, recording: Path, tmp_path: Path
) -> None:
    """Seeds in both views, no camera poses, the OpenCV tracker: the wrist (a moving camera)
    is annotated without a mask and says so; the trained policy reads no wrist mask, and
    ``rrs eval`` runs on it."""
    from rain_model import get_preset
    from rain_model.policy import RainPolicy
    from rain_model.trainer import fit
    from rrs.cli import main

    boxes = _both_views_boxes(demo_dataset, recording, tmp_path / "boxes.yaml")
    lab = tmp_path / "lab"
    summary = annotate(AnnotateConfig(src=recording, out=lab, registry="tabletop",
                                      boxes=str(boxes), progress=False))  # fmt: skip
    assert summary.masks["wrist"].startswith("no mask: RGB only")
    assert "moves with the hand" in summary.masks["wrist"] and "sam2" in summary.masks["wrist"]
    assert summary.masks["agentview"].startswith("tracked from")
    assert "label.segmentation.wrist" not in open_dataset(lab).meta.features
    cfg = get_preset("rain-tiny").replace(train={"stage1_steps": 3, "stage2_steps": 2,
                                                 "warmup_steps": 1})  # fmt: skip
    fit(lab, cfg, output_dir=tmp_path / "run", progress=False)
    policy = RainPolicy.from_pretrained(tmp_path / "run")
    assert policy.config.model.views == ("agentview", "wrist")
    assert policy.config.model.mask_views == ("agentview",)
    assert main(["eval", str(tmp_path / "run"), "--split", str(lab), "--max-episodes", "1",
                 "--no-closed-loop", "--open-loop", "--quiet"]) == 0  # fmt: skip


@pytest.mark.slow
def test_every_view_records_its_mask_status_and_confidence(demo_dataset: Path,
                                                           from_boxes: Path) -> None:  # fmt: skip
    """meta/rain says what each view got; what it distrusts and its least confident object
    are poorly tracked ones (IoU against the simulator's segmentation)."""
    record = read_rain_meta(from_boxes).label_params["mask_confidence"]
    assert set(record) == {"agentview", "wrist"}
    assert record["wrist"]["status"].startswith("propagated from 3-D")
    assert set(record["wrist"]["objects"]) <= set(ITEMS) and record["wrist"]["anchors"]
    objects = record["agentview"]["objects"]
    assert set(objects) == set(ITEMS)  # every seeded object, over every episode
    spans = [(s.start, s.stop) for s in SourceDataset(demo_dataset).episodes]
    assert all(o["frames"] == spans[-1][1] for o in objects.values())
    # what it distrusts is bad against the simulator's truth (here: the blue block of
    # episode 2, at IoU 0.33; renderers of other machines may track it better)
    for u in record["agentview"]["untrusted"]:
        got = mask_scores(demo_dataset, from_boxes, "agentview", [u["object"]],
                          spans=[spans[u["episode"]]]).pooled  # fmt: skip
        assert got < 0.5, (u, got)
    iou = {n: mask_scores(demo_dataset, from_boxes, "agentview", [n], spans=spans).pooled
           for n in ITEMS}  # fmt: skip
    least = min(objects, key=lambda n: objects[n]["confidence"])
    assert iou[least] <= float(np.median(list(iou.values()))), (least, iou, objects)


@pytest.mark.slow
def test_two_workers_track_the_same_masks(recording: Path) -> None:
    """A view's episodes tracked on 2 worker processes: the same id maps, bits, confidence."""
    from annotators.mask_stage import track_view
    from annotators.masks import OpenCVTracker
    from annotators.seeds import load_seeds
    from dataset_tools.engine import Engine

    source = SourceDataset(recording)
    seeds = [s for s in load_seeds(recording.parent / "boxes.yaml") if s.episode < 2]
    objects = {name: i + 1 for i, name in enumerate(sorted({s.object for s in seeds}))}
    one = track_view(source, "agentview", seeds, objects, OpenCVTracker())
    two = track_view(source, "agentview", seeds, objects, OpenCVTracker(),
                     engine=Engine(workers=2))  # fmt: skip
    assert one.ids.any() and np.array_equal(one.ids, two.ids)
    assert one.bits is not None and two.bits is not None
    assert np.array_equal(one.bits, two.bits)
    assert one.confidence == two.confidence and one.untrusted == two.untrusted


@pytest.mark.slow
def test_a_calibrated_wrist_camera_is_masked_from_3d(demo_dataset: Path,
                                                      from_boxes: Path) -> None:  # fmt: skip
    """``rrs annotate --cameras``: the wrist is masked from 3-D, against the simulator's
    segmentation (the issue's target at 64 px: wrist >= 0.6, agentview >= 0.7)."""
    spans = [(s.start, s.stop) for s in SourceDataset(demo_dataset).episodes]
    wrist = mask_scores(demo_dataset, from_boxes, "wrist", ITEMS, spans=spans)
    fixed = mask_scores(demo_dataset, from_boxes, "agentview", ITEMS, spans=spans)
    assert wrist.pooled >= 0.6 and fixed.pooled >= 0.7, (wrist.to_text(), fixed.to_text())
    assert np.mean(wrist.by_kind["object"]) >= 0.6, wrist.to_text()  # 0.75 measured
    meta = read_rain_meta(from_boxes)
    assert meta.cameras == read_rain_meta(demo_dataset).cameras  # the calibration used
    record = meta.label_params["mask_confidence"]["wrist"]
    placed = {a["source"] for ep in record["anchors"].values() for a in ep.values()}
    assert {"grasp", "two views"} <= placed
    grasped = {(s.episode, s.target) for s in meta.subtasks if s.action_type == "grasp"}
    for ep, objs in record["anchors"].items():
        for name, a in objs.items():
            assert (a["source"] == "grasp") == ((int(ep), name) in grasped)
