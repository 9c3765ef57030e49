"""The demonstration dataset: loads with lerobot, matches the contract, replays, is seeded."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from scipy.spatial.transform import Rotation

from dataset_tools.cameras import project
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from dataset_tools.segmentation import read_segmentation
from examples import scene
from examples.demo_data import DemoDataConfig, generate
from examples.sim import CAMERAS, TabletopSim
from rrs.core.robot import RobotModel


def _table(root: Path):
    files = sorted((root / "data").rglob("*.parquet"))
    return pq.read_table(files[0]).to_pandas() if len(files) == 1 else None


def test_loads_with_lerobot_and_matches_the_contract(demo_dataset: Path) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("rain/demo", root=demo_dataset, video_backend="pyav")
    assert ds.meta.info["codebase_version"] == "v3.0"
    assert ds.fps == 20 and ds.num_episodes == 3
    feats = ds.meta.features
    for cam in CAMERAS:
        assert feats[f"observation.images.{cam}"]["dtype"] == "video"
        assert feats[f"label.segmentation.{cam}"]["dtype"] == "uint8"  # not an image feature
        assert tuple(feats[f"label.segmentation.{cam}"]["shape"]) == (64 * 64,)
    assert tuple(feats["observation.state"]["shape"]) == (8,)
    assert tuple(feats["action"]["shape"]) == (7,)
    assert feats["label.sim_state"]["dtype"] == "float64"
    item = ds[5]
    assert tuple(item["observation.images.agentview"].shape) == (3, 64, 64)
    assert tuple(item["observation.state"].shape) == (8,)
    assert item["task"].startswith(("place", "put"))
    tasks = {ds[int(i)]["task"] for i in ds.meta.episodes["dataset_from_index"]}
    assert len(tasks) == 3  # one instruction per episode, one episode per family


def test_rain_metadata(demo_dataset: Path) -> None:
    meta = read_rain_meta(demo_dataset)
    assert meta.objects[scene.INSTANCE_IDS["red_cube"]] == "red_cube"
    assert meta.action_space.kind == "ee_delta" and meta.action_space.pos_scale == 0.05
    assert meta.action_space.rot_scale == 0.5 and meta.action_space.gripper_closed == 1.0
    assert meta.shapes["label.segmentation.agentview"] == [64, 64]
    lengths = _table(demo_dataset).groupby("episode_index").size()
    for ep, n in lengths.items():
        subs = meta.episode_subtasks(int(ep))
        assert subs[0].start == 0 and subs[-1].end == n - 1
        assert {s.action_type for s in subs} <= {"grasp", "release", "close"}
        assert all(s.target_id == meta.object_id(s.target) for s in subs)
    kinds = {s.action_type for s in meta.subtasks}
    assert kinds == {"grasp", "release", "close"}
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(demo_dataset / "meta/rain/scene.xml"))
    assert model.nbody == TabletopSim().model.nbody  # the stored scene is self-contained


def test_segmentation_ids_match_objects(demo_dataset: Path) -> None:
    """At each episode's first frame the pixel at each object's projected centre has its id."""
    meta = read_rain_meta(demo_dataset)
    calib = meta.cameras["agentview"]
    ds = open_dataset(demo_dataset)
    starts = [int(i) for i in ds.meta.episodes["dataset_from_index"]]
    layouts = [e["layout"] for e in meta.extra["episodes"]]
    hits = 0
    for start, layout in zip(starts, layouts, strict=True):
        ids = read_segmentation(demo_dataset, "agentview", start=start, stop=start + 1)[0]
        for name, (x, y, _) in layout["objects"].items():
            z = scene.object_spec(name).half_height
            uv, front = project(np.array([[x, y, z]]), calib)
            u, v = uv[0]
            assert front[0] and 1 <= u < calib["width"] - 1 and 1 <= v < calib["height"] - 1
            patch = ids[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2]
            assert np.median(patch) == scene.INSTANCE_IDS[name], name
            hits += 1
    assert hits == 9


def test_sim_state_restores_the_recorded_frame(demo_dataset: Path) -> None:
    table = _table(demo_dataset)
    row = table.iloc[120]
    with TabletopSim() as sim:
        sim.set_state(np.asarray(row["label.sim_state"], dtype=np.float64))
        assert np.allclose(sim.robot_state(), row["observation.state"], atol=1e-6)
        ds = open_dataset(demo_dataset)
        stored = read_segmentation(demo_dataset, "wrist", start=120, stop=121)[0]
        assert np.array_equal(ds[120]["label.segmentation.wrist"].numpy().reshape(64, 64), stored)
        assert np.array_equal(sim.render("wrist", 64).instances, stored)


def test_integrated_actions_reproduce_ee_motion(demo_dataset: Path) -> None:
    """p_0 + sum(a_k * 0.05) tracks the measured TCP within 2 mm, and orientation within
    0.01 rad. Pushing the drawer shut, the commanded path runs up to 1 cm into the contact
    (the fingers meet the drawer front before the TCP reaches its target), so episodes with
    a close subtask get 1 cm and 0.03 rad."""
    robot, table = RobotModel.panda(), _table(demo_dataset)
    meta = read_rain_meta(demo_dataset)
    for ep, d in table.groupby("episode_index"):
        st, act = np.stack(d["observation.state"].values), np.stack(d["action"].values)
        assert np.abs(act[:, :6]).max() <= 1.0
        poses = [robot.fk(q[:7].astype(float)) for q in st]
        pos = np.array([p for p, _ in poses])
        rot = Rotation.from_quat([q for _, q in poses])
        integ = pos[0] + np.vstack([np.zeros(3), np.cumsum(act[:-1, :3] * 0.05, axis=0)])
        r = rot[0]
        rot_err = []
        for k in range(len(act) - 1):
            r = Rotation.from_rotvec(act[k, 3:6] * 0.5) * r
            rot_err.append((r * rot[k + 1].inv()).magnitude())
        has_close = any(s.action_type == "close" for s in meta.episode_subtasks(int(ep)))
        tol = 0.01 if has_close else 0.002
        assert np.linalg.norm(integ - pos, axis=1).max() < tol, ep
        assert max(rot_err) < (0.03 if has_close else 0.01), ep


def _labels(root: Path) -> dict[str, np.ndarray]:
    t = _table(root)
    return {k: np.stack(t[k].values) for k in ("observation.state", "action", "label.sim_state")}


@pytest.mark.slow
def test_same_seed_same_dataset(tmp_path: Path) -> None:
    cfgs = [
        DemoDataConfig(out=tmp_path / n, episodes=1, seed=7, resolution=32,
                       families=("place_one",), progress=False)
        for n in ("a", "b")
    ]  # fmt: skip
    for cfg in cfgs:
        generate(cfg)
    a, b = (_labels(c.out) for c in cfgs)
    for key in a:
        assert a[key].tobytes() == b[key].tobytes(), key
    files = [next((c.out / "data").rglob("*.parquet")) for c in cfgs]
    seg = [pq.read_table(f)["label.segmentation.wrist"] for f in files]
    assert seg[0].equals(seg[1])
    for name in ("subtasks.json", "info.json"):
        assert (cfgs[0].out / "meta/rain" / name).read_bytes() == (
            cfgs[1].out / "meta/rain" / name
        ).read_bytes()
    info = json.loads((cfgs[0].out / "meta/rain/info.json").read_text())
    assert info["extra"]["generator"]["seed"] == 7
