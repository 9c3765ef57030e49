"""Target masks without simulator segmentation: OpenCV tracking, plug-in trackers, id maps."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from annotator_cases import BoxTracker, box_of, iou

from annotators.annotate import AnnotateConfig, annotate
from annotators.mask_stage import track_view
from annotators.mask_tracker import ObjectPrompt
from annotators.masks import OpenCVTracker, compose_ids, load_tracker
from annotators.seeds import BoxSeed
from annotators.source import SourceDataset
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR
from dataset_tools.segmentation import read_segmentation
from rrs.core.errors import ConfigError


@pytest.fixture(scope="module")
def rendered_episode(demo_dataset: Path) -> tuple[np.ndarray, np.ndarray]:
    """Episode 0 re-rendered at 128 px from label.sim_state: RGB and simulator ids."""
    from examples.sim import TabletopSim

    src = SourceDataset(demo_dataset)
    states = src.episode_columns(src.episodes[0]).columns["label.sim_state"]
    rgb, ids = [], []
    with TabletopSim() as sim:
        for s in states:
            sim.set_state(s)
            frame = sim.render("agentview", 128)
            rgb.append(frame.rgb)
            ids.append(frame.instances)
    return np.stack(rgb), np.stack(ids)


def test_opencv_tracker_reaches_iou_08_over_a_whole_episode(
    rendered_episode: tuple[np.ndarray, np.ndarray],
) -> None:
    rgb, ids = rendered_episode
    tracker = OpenCVTracker()
    for oid in (3, 5):  # the blue block (grasped, carried, placed) and its target plate
        truth = ids == oid
        masks = tracker.track(rgb, seed_frame=0, box=box_of(truth[0]))
        scores = iou(masks, truth)
        assert scores.mean() >= 0.8, (oid, scores.mean())
        assert masks.any(axis=(1, 2)).all()


def test_tracking_backwards_from_a_later_seed(
    rendered_episode: tuple[np.ndarray, np.ndarray],
) -> None:
    rgb, ids = rendered_episode
    truth = ids[:60] == 4  # the left plate, seeded in the last frame of the clip
    masks = OpenCVTracker().track(rgb[:60], seed_frame=59, box=box_of(truth[59]))
    assert iou(masks, truth).mean() >= 0.8


def test_compose_ids_keeps_the_smaller_object_on_top() -> None:
    plate = np.zeros((1, 6, 6), bool)
    plate[0, 1:5, 1:5] = True
    cube = np.zeros((1, 6, 6), bool)
    cube[0, 2:4, 2:4] = True
    ids = compose_ids({5: plate, 1: cube})
    assert ids.dtype == np.uint8
    assert (ids[0] == 1).sum() == 4 and (ids[0] == 5).sum() == 12 and (ids[0] == 0).sum() == 20
    with pytest.raises(ConfigError):
        compose_ids({300: cube})


def test_compose_ids_is_the_smallest_mask_per_pixel() -> None:
    """Random overlapping masks, ties included: each pixel takes the id whose mask has the
    fewest pixels in that frame, the smaller id on a tie, 0 where no mask is."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        drawn = rng.choice(np.arange(1, 30), rng.integers(1, 6), replace=False)
        ids = sorted(int(i) for i in drawn)
        masks = {i: rng.random((3, 5, 6)) < rng.uniform(0.1, 0.6) for i in ids}
        if len(ids) > 1:
            masks[ids[1]] = masks[ids[0]][:, ::-1].copy()  # equal areas: a tie
        got = compose_ids(masks)
        for t, y, x in np.ndindex(got.shape):
            over = [(masks[i][t].sum(), i) for i in ids if masks[i][t, y, x]]
            assert got[t, y, x] == (min(over)[1] if over else 0)


def test_objects_tracked_together_are_tracked_as_alone(
    rendered_episode: tuple[np.ndarray, np.ndarray],
) -> None:
    """track_objects shares the clip's colour cells; each object's masks are track()'s."""
    rgb, ids = rendered_episode
    rgb = rgb[:40]
    prompts = [ObjectPrompt(oid, 0, box_of(ids[0] == oid)) for oid in (3, 4, 5)]
    tracker = OpenCVTracker()
    together = tracker.track_objects(rgb, prompts)
    for p in prompts:
        assert np.array_equal(together[p.object_id],
                              tracker.track(rgb, seed_frame=p.frame, box=p.box))  # fmt: skip


def test_tracking_leaves_opencvs_threads_as_they_were(
    rendered_episode: tuple[np.ndarray, np.ndarray],
) -> None:
    cv2 = pytest.importorskip("cv2")
    rgb, ids = rendered_episode
    before = cv2.getNumThreads()
    OpenCVTracker().track(rgb[:5], seed_frame=0, box=box_of(ids[0] == 3))
    assert cv2.getNumThreads() == before


def test_plug_in_tracker_is_loaded_by_module_and_name(demo_dataset: Path) -> None:
    tracker = load_tracker("annotator_cases:BoxTracker")
    assert isinstance(tracker, BoxTracker)
    src = SourceDataset(demo_dataset)
    seeds = [BoxSeed(1, "wrist", 5, "red_cube", (2, 3, 10, 12))]
    ids = track_view(src, "wrist", seeds, {"red_cube": 1}, tracker).ids
    ep1 = src.episodes[1]
    assert ids[: ep1.start].max() == 0 and ids[ep1.stop :].max() == 0
    assert np.all(ids[ep1.start : ep1.stop, 3:12, 2:10] == 1)
    assert (ids[ep1.start : ep1.stop] == 1).sum() == ep1.length * 8 * 9
    with pytest.raises(ConfigError, match="cannot be loaded"):
        load_tracker("annotator_cases:NoSuchTracker")


def test_annotate_tracks_seeded_targets_when_segmentation_is_withheld(
    demo_dataset: Path, tmp_path: Path
) -> None:
    from lerobot.datasets.dataset_tools import remove_feature

    bare = tmp_path / "no_seg"
    segs = ["label.segmentation.agentview", "label.segmentation.wrist"]
    remove_feature(open_dataset(demo_dataset), segs, output_dir=bare, repo_id="test/no_seg")
    shutil.copytree(demo_dataset / RAIN_DIR, bare / RAIN_DIR)
    span = SourceDataset(demo_dataset).episodes[0]
    truth = read_segmentation(demo_dataset, "agentview", start=span.start, stop=span.stop)
    boxes = [
        {
            "episode": 0,
            "view": "agentview",
            "frame": 0,
            "object": name,
            "box": list(box_of(truth[0] == oid)),
        }
        for name, oid in (("red_cube", 1), ("right_plate", 5))
    ]
    (tmp_path / "boxes.yaml").write_text(yaml.safe_dump({"boxes": boxes}))
    out = tmp_path / "labelled"
    summary = annotate(
        AnnotateConfig(
            src=bare,
            out=out,
            registry="tabletop",
            boxes=str(tmp_path / "boxes.yaml"),
            progress=False,
        )
    )
    assert summary.masks["agentview"].startswith("tracked from 2 seed boxes")
    # meta/rain records the wrist camera's mount: it is masked from 3-D, both objects
    # placed on the base plane (nothing else places them: no wrist box, neither grasped)
    assert summary.masks["wrist"].startswith("propagated from 3-D (agentview masks")
    assert "objects: 2 by base plane" in summary.masks["wrist"]
    ds = open_dataset(out)
    assert {"label.segmentation.agentview", "label.segmentation.wrist"} <= set(ds.meta.features)
    ids = read_segmentation(out, "agentview")
    assert ids[span.stop :].max() == 0  # episodes without seeds: background only
    for oid in (1, 5):
        assert iou(ids[span.start : span.stop] == oid, truth == oid).mean() >= 0.6
    wrist = read_segmentation(out, "wrist", start=span.start, stop=span.stop)
    seen = read_segmentation(demo_dataset, "wrist", start=span.start, stop=span.stop)
    for oid in (1, 5):  # measured: 0.81 (cube, 14 frames), 0.58 (plate, 92 frames)
        shown = (seen == oid).sum(axis=(1, 2)) >= 4
        assert shown.sum() >= 10 and iou(wrist == oid, seen == oid)[shown].mean() >= 0.5
    cover = ds.meta.stats["label.segmentation.agentview"]["mean"]  # per-id coverage
    assert cover.shape == (256,)
    np.testing.assert_allclose(cover[5], (ids == 5).mean(), rtol=1e-9)
