"""The demo without its segmentation, annotated from boxes at frame 0 only (no registry)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from annotators.annotate import AnnotateConfig, annotate
from annotators.source import SourceDataset
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from dataset_tools.segmentation import read_id_maps, read_segmentation
from examples.mask_eval import mask_scores, naming_scores, seed_boxes

OBJECTS = {1: "red_cube", 2: "green_cylinder", 3: "blue_block", 4: "left_plate",
           5: "right_plate", 6: "drawer"}  # fmt: skip


@pytest.fixture(scope="module")
def from_boxes(demo_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    from lerobot.datasets.dataset_tools import remove_feature

    tmp = tmp_path_factory.mktemp("from_boxes")
    bare = tmp / "no_seg"
    segs = ["label.segmentation.agentview", "label.segmentation.wrist"]
    remove_feature(open_dataset(demo_dataset), segs, output_dir=bare, repo_id="test/no_seg")
    shutil.copytree(demo_dataset / RAIN_DIR, bare / RAIN_DIR)
    rows = []
    for span in SourceDataset(demo_dataset).episodes:
        truth = read_segmentation(demo_dataset, "agentview", start=span.start, stop=span.stop)
        rows += seed_boxes(truth, OBJECTS, episode=span.index, view="agentview")
    (tmp / "boxes.yaml").write_text(yaml.safe_dump({"boxes": rows}))
    out = tmp / "labelled"
    annotate(AnnotateConfig(src=bare, out=out, boxes=str(tmp / "boxes.yaml"), progress=False))
    return out


@pytest.mark.slow
def test_tracked_masks_reach_iou_06_at_64_px(demo_dataset: Path, from_boxes: Path) -> None:
    spans = [(s.start, s.stop) for s in SourceDataset(demo_dataset).episodes]
    scores = mask_scores(demo_dataset, from_boxes, "agentview", OBJECTS, spans=spans)
    assert scores.pooled >= 0.6, scores.to_text()
    assert set(scores.by_kind) == {"object", "plate", "drawer"}


@pytest.mark.slow
def test_targets_are_named_from_the_masks(demo_dataset: Path, from_boxes: Path) -> None:
    ok, total, bad = naming_scores(read_rain_meta(demo_dataset), read_rain_meta(from_boxes))
    assert total >= 6 and ok >= 0.95 * total, bad
    subtasks = read_rain_meta(from_boxes).subtasks
    released = [s for s in subtasks if s.action_type == "release"]
    assert released and all(s.held_object for s in released)  # the grasped object is held


@pytest.mark.slow
def test_per_object_masks_are_stored_and_cover_the_id_maps(from_boxes: Path) -> None:
    ids = read_segmentation(from_boxes, "agentview")
    bits = read_id_maps(from_boxes, "label.object_masks.agentview")
    assert bits.dtype == np.uint16 and bits.shape == ids.shape
    for oid in OBJECTS:
        own = (bits >> np.uint16(oid - 1)) & 1 > 0
        assert own[ids == oid].all()  # the composed map shows an object only inside its mask
    assert "label.object_masks.wrist" not in open_dataset(from_boxes).meta.features
