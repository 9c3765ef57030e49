"""Joint-absolute demonstrations (``--action-space joint``) and ``--like-recording`` output."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import RAIN_DIR, ActionSpace, read_rain_meta
from examples.joint_controller import JointPositionController
from examples.sim import TabletopSim
from rrs.core.errors import ConfigError
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]  # fixtures render demos

NAMES = [*PRESETS["panda"].joint_features, PRESETS["panda"].gripper_feature]


def _table(root: Path) -> pd.DataFrame:
    files = sorted((root / "data").rglob("*.parquet"))
    return pd.concat([pq.read_table(f).to_pandas() for f in files], ignore_index=True)


def _episodes(root: Path):
    return _table(root).groupby("episode_index")


def test_features_action_space_and_robot(panda_joint_dataset: Path) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("rain/panda_joint", root=panda_joint_dataset, video_backend="pyav")
    feats = ds.meta.features
    assert feats["action"]["names"] == NAMES and tuple(feats["action"]["shape"]) == (8,)
    assert feats["observation.state"]["names"] == NAMES
    assert tuple(ds[3]["action"].shape) == (8,)
    meta = read_rain_meta(panda_joint_dataset)
    space = meta.action_space
    assert space.kind == "joint_absolute"
    assert (space.gripper_open, space.gripper_closed) == (0.08, 0.0)
    assert meta.robot["name"] == "panda" and meta.robot["joint_units"] == "rad"
    assert {s.action_type for s in meta.subtasks} == {"grasp", "release", "close"}


def test_actions_are_the_next_frames_joint_targets(panda_joint_dataset: Path) -> None:
    """a_k[:7] is the commanded q of frame k + 1: the measured state of k + 1 follows it
    within the controller's tracking error (5 mrad in free space; pushing the drawer shut
    the fingers meet the front before the targets do, up to 30 mrad), and the gripper
    command switches exactly at the subtask table's grasp and release interaction frames."""
    meta = read_rain_meta(panda_joint_dataset)
    for ep, d in _episodes(panda_joint_dataset):
        st, act = np.stack(d["observation.state"].values), np.stack(d["action"].values)
        lag = np.abs(act[:-1, :7] - st[1:, :7]).max()
        has_close = any(s.action_type == "close" for s in meta.episode_subtasks(int(ep)))
        assert lag < (0.03 if has_close else 0.005), ep
        assert set(np.unique(act[:, 7]).tolist()) <= {0.0, np.float32(0.08)}
        for s in meta.episode_subtasks(int(ep)):
            k = s.interaction_frame
            if s.action_type == "grasp":
                assert act[k - 1, 7] == np.float32(0.08) and act[k, 7] == 0.0, (ep, s)
                assert 0.005 < st[s.end, 7] < 0.07  # the fingers rest on the object
            elif s.action_type == "release":
                assert act[k - 1, 7] == 0.0 and act[k, 7] == np.float32(0.08), (ep, s)


def test_replaying_joint_actions_repeats_each_demo(panda_joint_dataset: Path) -> None:
    meta = read_rain_meta(panda_joint_dataset)
    robot = RobotModel.panda()
    with TabletopSim() as sim:
        for ep, d in _episodes(panda_joint_dataset):
            st = np.stack(d["observation.state"].values).astype(float)
            sim.set_state(np.asarray(d.iloc[0]["label.sim_state"]))
            ctl = JointPositionController(sim, meta.action_space, robot=robot)
            err = []
            for k, a in enumerate(np.stack(d["action"].values)[:-1]):
                ctl.step(a)
                err.append(np.abs(sim.robot_state()[:7] - st[k + 1, :7]).max())
            assert max(err) < 2e-3, ep  # rad: interpolated targets vs TOPP-RA samples
            for s in meta.episode_subtasks(int(ep)):
                if s.action_type != "grasp":
                    assert sim.subtask_done(s.action_type, s.target, s.held_object), (ep, s)


def test_a_displaced_object_makes_the_joint_replay_fail(panda_joint_dataset: Path) -> None:
    meta = read_rain_meta(panda_joint_dataset)
    ep, d = next(iter(_episodes(panda_joint_dataset)))
    grasp, release = meta.episode_subtasks(int(ep))[:2]
    with TabletopSim() as sim:
        sim.set_state(np.asarray(d.iloc[0]["label.sim_state"]))
        adr = sim.model.joint(f"{grasp.target}_free").qposadr[0]
        sim.data.qpos[adr + 1] += 0.08  # 8 cm sideways: the recorded grasp closes on air
        sim.forward()
        JointPositionController(sim, meta.action_space).run(np.stack(d["action"].values))
        assert not sim.subtask_done("release", release.target, release.held_object)


def test_bad_joint_action_is_rejected(panda_joint_dataset: Path) -> None:
    meta = read_rain_meta(panda_joint_dataset)
    with TabletopSim() as sim:
        ctl = JointPositionController(sim, meta.action_space)
        with pytest.raises(ConfigError, match="8 finite numbers"):
            ctl.step(np.zeros(7))
        with pytest.raises(ConfigError, match="joint_absolute"):
            JointPositionController(sim, ActionSpace())  # the EE-delta default


def test_like_recording_has_no_simulator_labels(
    panda_joint_recording: Path, panda_joint_dataset: Path
) -> None:
    """Same seed, same motions; only what a real recording lacks is gone."""
    info = read_lerobot_info(panda_joint_recording)
    assert not [k for k in info.features if k.startswith("label.segmentation")]
    assert "label.sim_state" in info.features
    meta = read_rain_meta(panda_joint_recording)
    assert meta.subtasks == [] and meta.objects == {} and meta.cameras == {}
    assert meta.action_space.kind == "joint_absolute"
    assert (panda_joint_recording / RAIN_DIR / "scene.xml").is_file()
    rec, full = _table(panda_joint_recording), _table(panda_joint_dataset)
    full = full[full["episode_index"] < 2]
    for key in ("observation.state", "action", "label.sim_state"):
        a, b = np.stack(rec[key].values), np.stack(full[key].values)
        assert a.tobytes() == b.tobytes(), key


def test_noisy_copies_replay_each_layout_with_a_perturbed_state(
    panda_joint_dataset: Path, tmp_path: Path
) -> None:
    """``--joint-noise 0.03 --noisy-copies 1``: episode 0 is the clean demonstration of
    layout 0 (the same bytes as the unperturbed dataset's episode 0), episode 1 the same
    task and layout perturbed; the split of the dataset's layouts holds the clean one once."""
    from examples.demo_data import DemoDataConfig, generate
    from examples.evaluation.train_split import split_from_dataset

    out = tmp_path / "noisy"
    summary = generate(DemoDataConfig(out=out, episodes=2, seed=0, resolution=64, progress=False,
                                      action_space="joint", joint_noise=0.03,
                                      noisy_copies=1))  # fmt: skip
    assert summary.perturbed == 1
    eps = [d for _, d in _episodes(out)]
    clean = _table(panda_joint_dataset)
    clean = clean[clean["episode_index"] == 0]
    for key in ("observation.state", "action", "label.sim_state"):
        assert np.stack(eps[0][key].values).tobytes() == np.stack(clean[key].values).tobytes()
    recorded = read_rain_meta(out).extra["episodes"]
    assert recorded[0]["layout"] == recorded[1]["layout"]
    assert [(r["copy"], r["joint_noise"]) for r in recorded] == [(0, 0.0), (1, 0.03)]
    st = [np.stack(d["observation.state"].values)[:, :7] for d in eps]
    n = min(len(s) for s in st)
    assert np.abs(st[1][:n] - st[0][:n]).max() > 0.02  # rad: the copy was pushed off the plan
    split = split_from_dataset(out)
    assert [e.id for e in split.episodes] == ["train-00"]
