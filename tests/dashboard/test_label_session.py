"""The Label session on a demo dataset: names from the registry, boxes checked as annotate
checks them, saved files that annotate's readers read back, tracking, the timeline."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from annotators.registry import PRESETS, load_registry
from annotators.seeds import load_seeds
from dataset_tools.lerobot_io import open_dataset
from examples import scene
from rrs.core.errors import ConfigError, DatasetError
from rrs.dashboard.label import LabelSession


@pytest.fixture(scope="module")
def label(demo_dataset: Path) -> LabelSession:
    s = LabelSession()
    s.open(str(demo_dataset))
    return s


def _box(label: LabelSession, episode: int = 0, view: str = "agentview") -> dict:
    """A tight box around the episode's first named object at frame 0 (from the simulator's
    segmentation the demo dataset records)."""
    name = label.names(episode)[0]
    src = label.src
    rows = open_dataset(src.root).hf_dataset.select_columns([f"label.segmentation.{view}"])
    start = next(s.start for s in src.episodes if s.index == episode)
    seg = np.asarray(rows[start][f"label.segmentation.{view}"]).reshape(64, 64)
    ys, xs = np.nonzero(seg == scene.INSTANCE_IDS[name])
    return {"episode": episode, "view": view, "frame": 0, "object": name,
            "box": [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]}


def test_a_folder_that_is_not_a_dataset_is_refused_by_name(tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match=f"{tmp_path} is not a LeRobot dataset"):
        LabelSession().open(str(tmp_path))
    with pytest.raises(ConfigError, match="no dataset is open"):
        LabelSession().info()


def test_names_come_from_the_registry_for_each_episodes_task(label: LabelSession) -> None:
    info = label.info()
    assert info["views"] == ["agentview", "wrist"] and len(info["episodes"]) == 3
    for ep in info["episodes"]:
        rules = load_registry("tabletop").resolve(ep["task"], episode=ep["index"])
        assert ep["names"][0] == rules[0].target and set(ep["names"]) >= {r.target for r in rules}


def test_bad_boxes_are_refused_as_annotate_refuses_them(label: LabelSession) -> None:
    good = _box(label)
    with pytest.raises(ConfigError, match="not inside the 64x64"):
        label.set_boxes([{**good, "box": [50, 50, 70, 60]}])
    with pytest.raises(ConfigError, match="registry names are"):
        label.set_boxes([{**good, "object": "teapot"}])
    with pytest.raises(ConfigError, match="exactly the keys"):
        label.set_boxes([{"episode": 0, "box": [1, 2, 3, 4]}])


def test_saved_files_read_back_with_annotates_readers(label: LabelSession, tmp_path: Path,
                                                      demo_dataset: Path) -> None:  # fmt: skip
    rows = label.set_boxes([_box(label), _box(label, episode=1)])
    with pytest.raises(ConfigError, match="inside the dataset"):
        label.save(str(demo_dataset / "labels"))
    paths = label.save(str(tmp_path / "seeds"))
    seeds = load_seeds(paths["boxes"])
    assert [s.__dict__ | {"box": list(s.box)} for s in seeds] == rows
    assert load_registry(paths["registry"]).boxes == seeds
    assert not (demo_dataset / "labels").exists()


def test_saving_never_overwrites_the_registry_file_it_read(demo_dataset: Path,
                                                          tmp_path: Path) -> None:  # fmt: skip
    folder = tmp_path / "mine"
    folder.mkdir()
    registry = folder / "registry.yaml"
    registry.write_text(yaml.safe_dump(dict(PRESETS["tabletop"]), sort_keys=False))
    before = registry.read_bytes()
    label = LabelSession()
    label.open(str(demo_dataset), registry=str(registry))
    label.set_boxes([_box(label)])
    with pytest.raises(ConfigError, match="registry file .* is an input"):
        label.save(str(folder))
    assert registry.read_bytes() == before and not (folder / "boxes.yaml").exists()
    saved = label.save(str(tmp_path / "elsewhere"))
    assert load_registry(saved["registry"]).boxes == load_seeds(saved["boxes"])


def test_tracking_follows_the_box_and_the_timeline_is_the_subtask_table(
    label: LabelSession,
) -> None:
    box = _box(label)
    label.set_boxes([box])
    got = label.track(0, "agentview")
    frames = label.frames(0, "agentview")
    assert got["frames"] == len(frames) > 50
    masks = label.masks[(0, "agentview", box["object"])]
    timeline = label.timeline(0)
    # found in every frame up to its grasp; carried under the fingers it may be hidden
    assert masks[: timeline[0]["end"]].any(axis=(1, 2)).all()
    assert got["found"][box["object"]] == int(masks.any(axis=(1, 2)).sum()) > 0.5 * len(frames)
    mask = masks[0]
    x0, y0, x1, y1 = box["box"]
    assert mask.sum() > 3 and mask[y0:y1, x0:x1].sum() == mask.sum()  # inside its seed box
    assert [t["index"] for t in timeline] == list(range(len(timeline))) and timeline
    assert timeline[0]["target"] == box["object"] and timeline[-1]["end"] == len(frames) - 1
    assert label.frame_jpeg(0, "agentview", 3)[:2] == b"\xff\xd8"  # a JPEG
    with pytest.raises(ConfigError, match="frame 999"):
        label.frame_jpeg(0, "agentview", 999)
