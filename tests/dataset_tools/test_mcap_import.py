"""Importing recordings: frames line up with the stamps, streams match their functions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap_cases import FRONT, MAIN_BAG, WRIST, WRIST_TOL, mapping
from scipy.spatial.transform import Rotation

from dataset_tools.bag_synth import (
    START_NS,
    SynthBag,
    SynthCamera,
    SynthRecord,
    ee_poses,
    finger_values,
    image_index,
    joint_values,
    write_bag,
)
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.mcap_import import ImportSummary, import_mcap
from dataset_tools.rain_meta import read_rain_meta
from dataset_tools.sync import NS
from rrs.core.errors import DatasetError


def _frames(root: Path) -> list[dict[str, np.ndarray]]:
    ds = open_dataset(root)
    out = []
    for k in range(ds.num_frames):
        item = ds[k]
        row = {key: item[key].numpy() for key in item if key != "task"}
        for cam in ("front", "wrist"):
            img = row[f"observation.images.{cam}"]
            row[cam] = np.rint(img.transpose(1, 2, 0) * 255).astype(np.uint8)
        row["task"] = item["task"]
        out.append(row)
    return out


@pytest.fixture(scope="module")
def frames(imported: tuple[Path, ImportSummary]) -> list[dict[str, np.ndarray]]:
    return _frames(imported[0])


def test_every_slot_is_a_frame_or_a_counted_drop(
    imported: tuple[Path, ImportSummary], main_bag: tuple[Path, SynthRecord]
) -> None:
    _, s = imported
    slots = int(np.ceil(MAIN_BAG.duration_s * 30))  # the reference camera runs at fps
    front = main_bag[1].stamps[FRONT]
    assert s.dropped["reference camera"] == slots - front.size > 5
    assert s.frames + sum(s.dropped.values()) == slots
    assert s.episodes == 1 and s.frames > 40


def test_frames_line_up_with_the_stamps(
    frames: list[dict[str, np.ndarray]], main_bag: tuple[Path, SynthRecord]
) -> None:
    rec = main_bag[1]
    front, wrist = rec.stamps[FRONT], rec.stamps[WRIST]
    t = np.array([int(f["label.stamp_ns"]) for f in frames])
    # Each frame is a reference image: its stamp, and the image carrying that index.
    idx = np.searchsorted(front, t)
    np.testing.assert_array_equal(front[idx], t)
    np.testing.assert_array_equal([image_index(f["front"]) for f in frames], idx)
    # The other camera: the image nearest to the frame's time, within the tolerance.
    w = np.array([image_index(f["wrist"]) for f in frames])
    assert np.abs(wrist[w] - t).max() <= WRIST_TOL * NS
    nearest = np.abs(wrist[None, :] - t[:, None]).argmin(axis=1)
    np.testing.assert_array_equal(w, nearest)
    # lerobot's clock is the frame index over fps; the recording's clock is kept aside.
    np.testing.assert_allclose([float(f["timestamp"]) for f in frames],
                               np.arange(len(frames)) / 30, atol=1e-6)  # fmt: skip
    assert all(f["task"] == "put the block on the plate" for f in frames)


def test_state_action_and_pose_match_the_recorded_functions(
        frames: list[dict[str, np.ndarray]]) -> None:  # fmt: skip
    t = (np.array([int(f["label.stamp_ns"]) for f in frames]) - START_NS) / NS
    state = np.stack([f["observation.state"] for f in frames])
    action = np.stack([f["action"] for f in frames])
    # Linear interpolation of 100 Hz samples: error <= dt^2 / 8 * max|q''| (+ jitter).
    bound = 0.012**2 / 8 * 0.5 * (0.4 * np.pi) ** 2 + 1e-6
    assert np.abs(state[:, :7] - joint_values(t)).max() <= bound
    assert np.abs(state[:, 7] - 2.0 * finger_values(t)).max() <= 0.012**2 / 8 * 0.04 + 1e-6
    np.testing.assert_array_equal(action[:-1], state[1:])
    np.testing.assert_array_equal(action[-1], state[-1])
    pose = np.stack([f["observation.ee_pose"] for f in frames]).astype(float)
    truth = ee_poses(t)
    assert np.abs(pose[:, :3] - truth[:, :3]).max() < 1e-6  # linear in t: exact
    err = (Rotation.from_quat(pose[:, 3:]).inv() * Rotation.from_quat(truth[:, 3:])).magnitude()
    assert err.max() < 1e-5


def test_meta_rain_describes_the_joint_absolute_robot(imported: tuple[Path, ImportSummary]
                                                      ) -> None:  # fmt: skip
    root, s = imported
    meta = read_rain_meta(root)
    sp = meta.action_space
    assert (sp.kind, sp.gripper_open, sp.gripper_closed, sp.frame) == (
        "joint_absolute", 0.08, 0.0, "panda_link0")  # fmt: skip
    assert meta.robot["urdf"] == "example-robot-data:panda_description/urdf/panda.urdf"
    assert meta.robot["ee_frame"] == "panda_hand_tcp"
    assert meta.robot["arm_joints"] == [f"panda_joint{i}" for i in range(1, 8)]
    assert meta.robot["ee_pose_frame"] == "panda_link0"
    (row,) = meta.extra["episodes"]
    assert (row["episode"], row["bag"], row["frames"]) == (0, "main.mcap", s.frames)
    assert row["dropped"] == s.dropped
    ds = open_dataset(root)
    assert ds.meta.features["action"]["names"][-1] == "gripper"
    assert ds.meta.robot_type == "franka_panda"


def test_rrs_validate_passes_on_an_imported_dataset(imported: tuple[Path, ImportSummary],
                                                    capsys: pytest.CaptureFixture[str]
                                                    ) -> None:  # fmt: skip
    from rrs.cli import main

    root, _ = imported
    assert read_rain_meta(root).shapes["label.stamp_ns"] == [1]  # every label has its shape
    assert main(["validate", str(root)]) == 0
    out = capsys.readouterr().out
    assert "schema.meta_rain" in out and "not annotated" in out


def test_markers_split_bags_and_tasks_come_from_markers_bags_or_the_mapping(
        tmp_path: Path) -> None:  # fmt: skip
    cam = (SynthCamera(FRONT, 30.0, jitter_s=0.002),)
    a = SynthBag(
        cameras=cam,
        duration_s=2.0,
        seed=2,
        markers=((0.2, "start: pour the water"), (0.9, "stop"), (1.2, "start")),
    )
    b = SynthBag(cameras=cam, duration_s=0.6, seed=3)
    write_bag(tmp_path / "a.mcap", a)
    rec_b = write_bag(tmp_path / "b.mcap", b)
    m = mapping(cameras={"front": {"topic": FRONT}}, ee_pose=None,
                markers={"topic": "/episode"}, tasks={"b": "wipe the table"})  # fmt: skip
    with pytest.raises(DatasetError, match="topic /episode .markers. is not in the bag"):
        import_mcap([tmp_path / "b.mcap"], m, out=tmp_path / "x", progress=False)
    m_plain = mapping(cameras={"front": {"topic": FRONT}}, ee_pose=None)
    s = import_mcap([tmp_path / "a.mcap"], m, out=tmp_path / "ds", progress=False)
    s2 = import_mcap([tmp_path / "b.mcap"], m_plain, out=tmp_path / "ds2", progress=False)
    assert (s.episodes, s2.episodes) == (2, 1)
    ds = open_dataset(tmp_path / "ds")
    eps = ds.hf_dataset["episode_index"]
    t = (np.asarray(ds.hf_dataset["label.stamp_ns"]).ravel() - START_NS) / NS
    e0, e1 = t[np.asarray(eps) == 0], t[np.asarray(eps) == 1]
    assert 0.2 <= e0.min() < 0.25 and 0.85 < e0.max() <= 0.9
    assert 1.2 <= e1.min() < 1.25 and e1.max() > 1.9
    tasks = [ds.meta.episodes[i]["tasks"][0] for i in range(2)]
    assert tasks == ["pour the water", "put the block on the plate"]
    rows = read_rain_meta(tmp_path / "ds").extra["episodes"]
    assert [r["window_ns"][0] - START_NS for r in rows] == [round(0.2 * NS), round(1.2 * NS)]
    ds2 = open_dataset(tmp_path / "ds2")
    assert ds2.meta.episodes[0]["tasks"][0] == "put the block on the plate"
    assert ds2.num_frames == rec_b.stamps[FRONT].size - s2.dropped.get("joint states", 0)
    m_bag = mapping(cameras={"front": {"topic": FRONT}}, ee_pose=None, tasks={"b": "wipe"})
    s3 = import_mcap([tmp_path / "b.mcap"], m_bag, out=tmp_path / "ds3", progress=False)
    assert open_dataset(tmp_path / "ds3").meta.episodes[0]["tasks"][0] == "wipe"
    assert s3.frames == s2.frames


def test_a_marker_window_inside_a_camera_gap_plans_no_frames(tmp_path: Path) -> None:
    from dataset_tools.mcap_plan import plan_bag
    from dataset_tools.rosbag2 import open_recording

    spec = SynthBag(cameras=(SynthCamera(FRONT, 30.0, gap_s=(0.3, 0.9)),), duration_s=1.5,
                    markers=((0.4, "start"), (0.8, "stop"), (1.0, "start:second")))  # fmt: skip
    rec = write_bag(tmp_path / "g.mcap", spec)
    m = mapping(cameras={"front": {"topic": FRONT}}, ee_pose=None, markers={"topic": "/episode"})
    with open_recording(tmp_path / "g.mcap") as bag:
        plans = plan_bag(bag, m)
    assert [p.frames for p in plans] == [0, int((rec.stamps[FRONT] >= START_NS + NS).sum())]
    assert [p.task for p in plans] == ["put the block on the plate", "second"]
    np.testing.assert_array_equal(plans[1].action[:-1], plans[1].state[1:])
