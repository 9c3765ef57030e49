"""``rrs demo-data --robot so101``: demos that grasp and place, recorded as lerobot-record
writes an SO-101 session (names, degrees, gripper 0..100, 30 fps, leader as ``action``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from examples import so101_scene as so
from examples.replay_scene import open_scene
from examples.so101_sim import So101Sim
from validators.replay import Judge, replay_actions

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]  # fixtures render demos

LEROBOT_SO101_NAMES = ["shoulder_pan.pos", "shoulder_lift.pos", "elbow_flex.pos",
                       "wrist_flex.pos", "wrist_roll.pos", "gripper.pos"]  # fmt: skip


def _table(root: Path) -> pd.DataFrame:
    files = sorted((root / "data").rglob("*.parquet"))
    return pd.concat([pq.read_table(f).to_pandas() for f in files], ignore_index=True)


def test_features_are_lerobot_records(so101_dataset: Path) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("rain/so101", root=so101_dataset, video_backend="pyav")
    assert ds.fps == 30 and ds.meta.robot_type == "so101_follower" and ds.num_episodes == 2
    for key in ("observation.state", "action"):
        f = ds.meta.features[key]
        assert f["dtype"] == "float32" and tuple(f["shape"]) == (6,)
        assert f["names"] == LEROBOT_SO101_NAMES
    for cam in ("front", "wrist"):
        assert ds.meta.features[f"observation.images.{cam}"]["dtype"] == "video"
    assert tuple(ds[10]["observation.images.front"].shape) == (3, 64, 64)
    meta = read_rain_meta(so101_dataset)
    space = meta.action_space
    assert space.kind == "joint_absolute" and (space.gripper_open, space.gripper_closed) == (
        100.0, 0.0)  # fmt: skip
    assert meta.robot["name"] == "so101" and meta.robot["joint_units"] == "deg"
    assert meta.robot["joint_features"] == LEROBOT_SO101_NAMES[:5]


def test_units_degrees_and_gripper_percent(so101_dataset: Path) -> None:
    """The state is the follower's joints in degrees (URDF rad = deg2rad) and its gripper
    in 0..100 over the joint's range, as the restored simulator state says."""
    t = _table(so101_dataset)
    with So101Sim() as sim:
        for k in (0, 57, 140, len(t) - 1):
            sim.set_state(np.asarray(t["label.sim_state"][k]))
            st = t["observation.state"][k]
            assert np.allclose(np.deg2rad(st[:5]), sim.arm_q, atol=1e-6)
            g = sim.data.qpos[sim.model.joint(so.GRIPPER_JOINT).qposadr[0]]
            expect = 100 * (g - so.GRIPPER_Q_CLOSED) / (so.GRIPPER_Q_OPEN - so.GRIPPER_Q_CLOSED)
            assert st[5] == pytest.approx(expect, abs=1e-3)
    states = np.stack(t["observation.state"].values)
    assert states[:, 5].min() >= 0.0 and states[:, 5].max() <= 100.0
    assert np.abs(states[:, :5]).max() > 30.0  # degrees, not radians


def test_action_is_the_leader_a_few_frames_ahead(so101_dataset: Path) -> None:
    """The follower state reproduces the leader's action best 1-4 frames later."""
    for _, d in _table(so101_dataset).groupby("episode_index"):
        act, st = np.stack(d["action"].values), np.stack(d["observation.state"].values)
        err = [np.abs(act[: len(act) - s, :5] - st[s:, :5]).mean() for s in range(8)]
        best = int(np.argmin(err))
        assert 1 <= best <= 4 and err[best] < 0.5 * err[0], err


def test_demos_grasp_and_place(so101_dataset: Path) -> None:
    """Judged by the simulator: every grasp holds its object off the table at the grasp's
    end, every release leaves it on its plate; interactions are read from the follower."""
    meta = read_rain_meta(so101_dataset)
    summary = json.loads((so101_dataset.parent / "summary.json").read_text())
    assert summary["episodes"] == 2
    assert summary["attempts"] == 2 + sum(summary["discarded"].values())
    t = _table(so101_dataset)
    with So101Sim() as sim:
        for ep, d in t.groupby("episode_index"):
            states = np.stack(d["label.sim_state"].values)
            grip = np.stack(d["observation.state"].values)[:, 5]
            for s in meta.episode_subtasks(int(ep)):
                sim.set_state(states[s.end])
                if s.action_type == "grasp":
                    assert sim.body_pos(s.target)[2] > so.object_spec(s.target).half_height - 0.002
                    assert sim.is_held(s.target) or sim._contact_bodies(s.target) >= {
                        so.FIXED_JAW_BODY, so.MOVING_JAW_BODY}, (ep, s)  # fmt: skip
                    k = s.interaction_frame  # the follower has stopped closing on the object
                    assert grip[k - 3] - grip[k] > 1.0 and abs(grip[k + 1] - grip[k]) < 0.3
                    assert 5.0 < grip[s.end] < 40.0  # jaws on the object, not shut
                else:
                    assert sim.is_on_plate(s.held_object, s.target), (ep, s)
                    k = s.interaction_frame  # the follower has started opening
                    assert grip[k] > grip[k - 2] and grip[k - 2] - grip[k - 4] < 0.6


def test_recorded_segments_replay_in_degrees(so101_dataset: Path) -> None:
    meta = read_rain_meta(so101_dataset)
    d = _table(so101_dataset)
    d = d[d["episode_index"] == 0]
    actions, states = np.stack(d["action"].values), np.stack(d["label.sim_state"].values)
    with open_scene(so101_dataset, meta.action_space) as scene:
        assert isinstance(scene.sim, So101Sim) and scene._ctl.unit == pytest.approx(np.pi / 180)
        for s in meta.episode_subtasks(0):
            out = replay_actions(scene, states[s.start], actions[s.start : s.end + 1],
                                 Judge(s.action_type, s.target, s.held_object),
                                 space=meta.action_space)  # fmt: skip
            assert out.success, s
            assert out.max_tracking_error < 0.02  # m: servo lag behind the leader


def test_like_recording(so101_recording: Path, so101_dataset: Path) -> None:
    info = read_lerobot_info(so101_recording)
    assert not [k for k in info.features if k.startswith("label.segmentation")]
    meta = read_rain_meta(so101_recording)
    assert meta.subtasks == [] and meta.objects == {}
    assert (so101_recording / RAIN_DIR / "scene.xml").is_file()
    a, b = _table(so101_recording), _table(so101_dataset)
    for key in ("observation.state", "action", "label.sim_state"):
        assert np.stack(a[key].values).tobytes() == np.stack(b[key].values).tobytes(), key


def test_first_frame_boxes_cover_each_episodes_targets(so101_recording: Path) -> None:
    """The seeds a user would draw: every target of every episode is boxed in ``front``,
    inside the 64 px image (from the stored scene and ``label.sim_state``)."""
    from examples.sim_boxes import first_frame_boxes

    rows = first_frame_boxes(so101_recording)
    meta = read_rain_meta(so101_recording)
    for ep, info in enumerate(meta.extra["episodes"]):
        boxed = {r["object"] for r in rows if r["episode"] == ep and r["view"] == "front"}
        targets = set(info["layout"]["objects"]) | set(info["layout"]["plates"])
        assert targets <= boxed, (ep, targets - boxed)
    assert all(0 <= r["box"][0] < r["box"][2] <= 64 and 0 <= r["box"][1] < r["box"][3] <= 64
               for r in rows)  # fmt: skip
