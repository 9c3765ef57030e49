"""``rrs inspect``: masks tinted where the target is, plan goals where the calibration puts them."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import av
import numpy as np
from annotator_cases import Annotated
from PIL import Image

from annotators.drawing import GOAL_COLOR, JUNCTION_COLOR, draw_overlays, retarget_overlays, upscale
from annotators.inspection import InspectConfig, inspect_episode
from dataset_tools.cameras import project
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from dataset_tools.segmentation import read_segmentation
from rrs.cli import main

SCALE = 4
HEADER = 14 * 2 + 4  # two caption lines
VIEW_CAPTION = 14 + 4


def test_frame_png_tints_the_target_and_marks_the_projected_goal(
    annotated: Annotated, tmp_path: Path
) -> None:
    rc = main(["inspect", str(annotated.out), "--episode", "0", "--frames", "0", "40",
               "--out", str(tmp_path), "--json", str(tmp_path / "s.json")])  # fmt: skip
    assert rc == 0
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["projected"] == {"agentview": True, "wrist": True}
    png = np.asarray(Image.open(tmp_path / "frame_0000.png").convert("RGB"))
    assert png.shape == (HEADER + VIEW_CAPTION + 64 * SCALE, 2 * 64 * SCALE, 3)
    ds = open_dataset(annotated.out)
    row = ds.hf_dataset.with_format("numpy")[0]
    ids = read_segmentation(annotated.out, "agentview", start=0, stop=1)[0]
    target = ids == int(row["label.target_id"])
    assert target.sum() > 5
    tile = png[HEADER + VIEW_CAPTION :, : 64 * SCALE].astype(int)
    tinted = tile[SCALE // 2 :: SCALE, SCALE // 2 :: SCALE][target]
    assert (tinted[:, 0] + tinted[:, 2] - 2 * tinted[:, 1]).mean() > 150  # magenta-ish
    meta = read_rain_meta(annotated.out)
    for view, x0 in (("agentview", 0), ("wrist", 64 * SCALE)):
        ee = row["label.ee_pose"].astype(float)
        uv, front = project(
            row["label.plan"].reshape(8, 3)[-1:], meta.cameras[view], (ee[:3], ee[3:])
        )
        u, v = np.round(uv[0] * SCALE - 0.5).astype(int)
        if front[0] and 0 <= u < 64 * SCALE and 0 <= v < 64 * SCALE:
            assert tuple(png[HEADER + VIEW_CAPTION + v, x0 + u]) == GOAL_COLOR
    assert (tmp_path / "frame_0040.png").is_file()
    timeline = Image.open(tmp_path / "timeline_0.png")
    assert timeline.size[0] == 1000
    with av.open(str(tmp_path / "episode_0.mp4")) as c:
        assert sum(1 for _ in c.decode(video=0)) == ds.meta.episodes[0]["length"]


def test_without_calibration_the_plan_is_drawn_in_3d(annotated: Annotated, tmp_path: Path) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(annotated.out, copy)
    info = json.loads((copy / "meta/rain/info.json").read_text())
    info["cameras"] = {}
    (copy / "meta/rain/info.json").write_text(json.dumps(info))
    s = inspect_episode(
        InspectConfig(dataset=copy, episode=2, out=tmp_path / "o", frames=(150,), video=False)
    )
    assert s.projected == {"agentview": False, "wrist": False}
    assert (tmp_path / "o/plan3d_0150.png").is_file() and s.video is None


def test_retarget_overlays_are_drawn_by_the_same_projection() -> None:
    calib = {"width": 32, "height": 32, "fx": 20.0, "fy": 20.0, "cx": 16.0, "cy": 16.0,
             "mount": "base", "T_mount_cam": np.eye(4).tolist()}  # fmt: skip
    approach = np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 1.0]])
    junction = np.array([0.2125, 0.1125, 1.0])  # -> (u, v) = (20.25, 18.25) px at scale 1
    remainder = np.array([[0.2125, 0.1125, 1.0], [0.3, 0.1, 1.0]])
    overlays = retarget_overlays(approach, junction, remainder)
    img = draw_overlays(upscale(np.zeros((32, 32, 3), np.uint8), 2), overlays, calib, None, scale=2)
    assert tuple(img[36, 40]) == JUNCTION_COLOR  # 2 * 18.25 - 0.5 = 36, 2 * 20.25 - 0.5 = 40
    assert img[2 * 16, 2 * 16 + 1 : 2 * 18].any()  # the approach line from (16, 16) to (18, 16)
