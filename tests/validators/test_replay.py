"""Physics replay: a recorded segment succeeds, the same segment with its target moved fails."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from dataset_tools.rain_meta import read_rain_meta
from examples.replay_scene import open_scene
from validators.replay import Judge, replay_actions, success_table


@pytest.fixture(scope="module")
def episodes(demo_dataset: Path) -> dict[int, dict[str, np.ndarray]]:
    table = pq.read_table(
        next((demo_dataset / "data").rglob("*.parquet")),
        columns=["episode_index", "action", "label.sim_state"],
    ).to_pandas()
    return {
        int(e): {
            "action": np.stack(d["action"].values),
            "state": np.stack(d["label.sim_state"].values),
        }
        for e, d in table.groupby("episode_index")
    }


def test_recorded_grasp_succeeds_and_a_displaced_target_fails(
    demo_dataset: Path, episodes: dict[int, dict[str, np.ndarray]]
) -> None:
    meta = read_rain_meta(demo_dataset)
    grasp = meta.episode_subtasks(0)[0]
    ep = episodes[0]
    actions = ep["action"][grasp.start : grasp.end + 1]
    judge = Judge("grasp", grasp.target)
    with open_scene(demo_dataset, meta.action_space) as scene:
        good = replay_actions(
            scene,
            ep["state"][grasp.start],
            actions,
            judge,
            space=meta.action_space,
            method="recorded",
        )
        assert good.success and good.ik_failures == 0 and good.max_tracking_error < 0.005
        assert good.steps == grasp.end - grasp.start + 1
        scene.set_state(ep["state"][grasp.start])
        adr = scene.sim.model.joint(f"{grasp.target}_free").qposadr[0]
        scene.sim.data.qpos[adr + 1] += 0.06  # 6 cm sideways: the recorded grasp closes on air
        bad = replay_actions(
            scene, scene.get_state(), actions, judge, space=meta.action_space, method="recorded"
        )
        assert not bad.success
    table = success_table([good, bad])
    assert table["action_type=grasp"] == {"trials": 2.0, "successes": 1.0, "rate": 0.5}


def test_recorded_release_succeeds_and_a_moved_plate_fails(
    demo_dataset: Path, episodes: dict[int, dict[str, np.ndarray]]
) -> None:
    meta = read_rain_meta(demo_dataset)
    release = meta.episode_subtasks(0)[1]
    ep = episodes[0]
    actions = ep["action"][release.start : release.end + 1]
    judge = Judge("release", release.target, release.held_object)
    with open_scene(demo_dataset, meta.action_space) as scene:
        ok = replay_actions(
            scene, ep["state"][release.start], actions, judge, space=meta.action_space
        )
        assert ok.success
        scene.set_state(ep["state"][release.start])
        plate = scene.sim.model.body(release.target).mocapid[0]
        scene.sim.data.mocap_pos[plate, 0] += 0.12  # plate moved
        moved = replay_actions(scene, scene.get_state(), actions, judge, space=meta.action_space)
        assert not moved.success
