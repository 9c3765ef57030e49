"""The Label page in headless Chromium: a box drawn on a frame is named, saved, and the
saved ``boxes.yaml`` and registry are what ``rrs annotate`` reads."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from dashboard_helpers import wait_for

from annotators.seeds import load_seeds
from dataset_tools.lerobot_io import open_dataset
from examples import scene

pytestmark = [pytest.mark.slow, pytest.mark.browser]


def _message(chrome) -> str:
    return chrome.find_element("id", "message").text


def test_a_drawn_box_is_saved_and_rrs_annotate_reads_it(chrome, server, demo_dataset: Path,
                                                        tmp_path: Path) -> None:  # fmt: skip
    from selenium.webdriver.common.action_chains import ActionChains

    from rrs.cli import main

    chrome.get(server.url + "/label")
    chrome.find_element("id", "dataset").send_keys(str(tmp_path))  # not a dataset first
    chrome.find_element("id", "btn-open").click()
    wait_for(lambda: "is not a LeRobot dataset" in _message(chrome), what="the refusal")
    field = chrome.find_element("id", "dataset")
    field.clear()
    field.send_keys(str(demo_dataset))
    chrome.find_element("id", "btn-open").click()
    wait_for(lambda: _message(chrome).startswith("opened"), what="the dataset")
    name = chrome.execute_script("return document.getElementById('object').value")
    # the object's box at frame 0, from the segmentation the demo dataset records
    label = server.app.state.label
    rows = open_dataset(label.src.root).hf_dataset.select_columns(["label.segmentation.agentview"])
    seg = np.asarray(rows[0]["label.segmentation.agentview"]).reshape(64, 64)
    ys, xs = np.nonzero(seg == scene.INSTANCE_IDS[name])
    box = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]
    canvas = chrome.find_element("id", "boxes")
    s = canvas.size["width"] / 64
    half = canvas.size["width"] / 2
    ActionChains(chrome).move_to_element_with_offset(
        canvas, round(box[0] * s - half) + 1, round(box[1] * s - half) + 1).click_and_hold() \
        .move_by_offset(round((box[2] - box[0]) * s), round((box[3] - box[1]) * s)) \
        .release().perform()  # fmt: skip
    wait_for(lambda: len(chrome.find_elements("css selector", "#box-rows tr")) == 1,
             what="a box row")
    wait_for(lambda: label.boxes, what="the box on the server")
    out = tmp_path / "seeds"
    chrome.find_element("id", "out").send_keys(str(out))
    chrome.find_element("id", "btn-save").click()
    wait_for(lambda: _message(chrome).startswith("saved"), what="the save")
    (seed,) = load_seeds(out / "boxes.yaml")
    assert (seed.episode, seed.view, seed.frame, seed.object) == (0, "agentview", 0, name)
    assert np.abs(np.array(seed.box) - box).max() <= 1  # drawn to the pixel
    args = ["annotate", str(demo_dataset), "--registry", str(out / "registry.yaml"), "--boxes",
            str(out / "boxes.yaml"), "--quiet"]  # fmt: skip
    assert main([*args, "--out", str(tmp_path / "labelled")]) == 0
    broken = tmp_path / "broken"
    shutil.copytree(out, broken)
    (broken / "boxes.yaml").write_text((out / "boxes.yaml").read_text().replace(name, "teapot"))
    args = [a.replace(str(out), str(broken)) for a in args]
    assert main([*args, "--out", str(tmp_path / "refused")]) == 2  # it reads the file
    chrome.get("about:blank")
