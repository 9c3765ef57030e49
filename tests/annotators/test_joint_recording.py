"""``rrs annotate`` on the Panda demo written like a real recording (joint-absolute actions,
no segmentation, no subtask table): the path a real user takes, checked against the
subtask table the generator wrote for the same episodes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dataset_tools.rain_meta import read_rain_meta
from rrs.cli import main

pytestmark = pytest.mark.slow


def test_joint_recording_annotates_like_the_generators_table(
    panda_joint_recording: Path, panda_joint_dataset: Path, tmp_path: Path
) -> None:
    out = tmp_path / "labelled"
    argv = ["annotate", str(panda_joint_recording), "--out", str(out), "--registry", "tabletop",
            "--quiet", "--json", str(tmp_path / "summary.json")]  # fmt: skip
    assert main(argv) == 0
    meta = read_rain_meta(out)
    assert meta.action_space.kind == "joint_absolute"
    assert (meta.action_space.gripper_open, meta.action_space.gripper_closed) == (0.08, 0.0)
    assert meta.robot["name"] == "panda" and meta.robot["joint_units"] == "rad"
    truth = read_rain_meta(panda_joint_dataset)
    for episode in (0, 1):
        found, want = meta.episode_subtasks(episode), truth.episode_subtasks(episode)
        assert [(s.action_type, s.target) for s in found] == [
            (s.action_type, s.target) for s in want
        ]
        for f, t in zip(found, want, strict=True):
            # the generator records the command frame; the follower's fingers answer 0-1 later
            assert 0 <= f.interaction_frame - t.interaction_frame <= 1 or t.action_type == "close"
            assert abs(f.end - t.end) <= 2
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["action_space"] == "joint_absolute" and summary["unnamed_targets"] == 0
