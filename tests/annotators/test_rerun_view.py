"""``rrs view``: the rerun recording of an episode, read back with rerun's dataframe API."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from dataset_tools.segmentation import read_segmentation
from rrs.cli import main


def _column(path: Path, entity: str, component: str) -> list:
    import rerun.dataframe as rdf

    rec = rdf.load_recording(str(path))
    table = rec.view(index="frame", contents=entity).select().read_all()
    frames = table.column("frame").to_pylist()
    values = table.column(f"{entity}:{component}").to_pylist()
    return [v for _, v in sorted(zip(frames, values, strict=True))]


def _static(path: Path, entity: str, component: str) -> list:
    import rerun.dataframe as rdf

    table = rdf.load_recording(str(path)).view(index=None, contents=entity).select().read_all()
    return table.column(f"{entity}:{component}").to_pylist()[0]


def _entities(path: Path) -> set[str]:
    import rerun.dataframe as rdf

    return {c.entity_path for c in rdf.load_recording(str(path)).schema().component_columns()}


@pytest.mark.slow
def test_recording_holds_images_masks_plans_label_sets_progress_and_subtasks(
    augmented: Path, tmp_path: Path
) -> None:
    out = tmp_path / "ep1.rrd"
    assert main(["view", str(augmented), "--episode", "1", "--out", str(out)]) == 0
    views = ("agentview", "wrist")
    want = {
        f"/cameras/{v}/{k}" for v in views for k in ("rgb", "segmentation", "target", "plan", "rrs")
    }
    want |= {"/world/ee", "/world/plan", "/world/rrs/plan", "/world/rrs/approach", "/subtasks",
             "/subtasks/index", "/progress/completion", "/progress/distance", "/action",
             "/progress/alignment", "/progress/hand_state", "/observation/state"}  # fmt: skip
    assert want <= _entities(out)
    ds, meta = open_dataset(augmented), read_rain_meta(augmented)
    row = ds.meta.episodes[1]
    a, b = int(row["dataset_from_index"]), int(row["dataset_to_index"])
    labels = ds.hf_dataset.with_format("numpy")[a:b]
    completion = _column(out, "/progress/completion", "Scalars:scalars")
    np.testing.assert_allclose(np.ravel(completion), labels["label.completion"].ravel())
    # The segmentation layer holds the stored ids, frame by frame.
    seg = _column(out, "/cameras/agentview/segmentation", "SegmentationImage:buffer")
    maps = read_segmentation(augmented, "agentview", start=a, stop=b)
    t = 40
    np.testing.assert_array_equal(np.asarray(seg[t][0], np.uint8).reshape(maps.shape[1:]), maps[t])
    # Class names of the segmentation layers: the objects of meta/rain.
    ctx = _static(out, "/", "AnnotationContext:context")
    names = {c["class_description"]["info"]["id"]: c["class_description"]["info"]["label"]
             for c in ctx[0]}  # fmt: skip
    assert {i: n for i, n in names.items() if i} == meta.objects
    # One subtask span entry per subtask, at its start frame.
    texts = [x for x in _column(out, "/subtasks", "TextLog:text") if x]
    assert len(texts) == len(meta.episode_subtasks(1))
    # Approach curves exist where frames have valid label sets.
    strips = _column(out, "/world/rrs/approach", "LineStrips3D:strips")
    valid = labels["label.rrs.valid"] > 0.5
    assert [len(s or []) for s in strips] == valid.sum(axis=1).tolist()


@pytest.mark.slow
def test_a_dataset_without_labels_or_meta_rain_gives_images_state_and_action(
    demo_dataset: Path, tmp_path: Path
) -> None:
    bare = tmp_path / "bare"
    shutil.copytree(demo_dataset, bare)
    shutil.rmtree(bare / RAIN_DIR)
    out = tmp_path / "ep0.rrd"
    assert main(["view", str(bare), "--episode", "0", "--out", str(out)]) == 0
    got = _entities(out)
    assert {"/cameras/agentview/rgb", "/cameras/wrist/segmentation", "/observation/state",
            "/action"} <= got  # fmt: skip
    assert not any(p.startswith(("/progress", "/world/")) or p.endswith("/target") for p in got)
    assert main(["view", str(bare), "--episode", "9", "--out", str(tmp_path / "x.rrd")]) == 2
