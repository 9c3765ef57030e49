"""Physics replay of joint-absolute actions: recorded segments succeed, displaced ones fail."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from dataset_tools.rain_meta import read_rain_meta
from examples.joint_controller import JointPositionController
from examples.replay_scene import open_scene
from validators.replay import Judge, replay_actions

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]  # fixtures render demos


def _episode(root: Path, ep: int) -> tuple[np.ndarray, np.ndarray]:
    files = sorted((root / "data").rglob("*.parquet"))
    t = pq.read_table(files[0], columns=["episode_index", "action", "label.sim_state"]).to_pandas()
    d = t[t["episode_index"] == ep]
    return np.stack(d["action"].values), np.stack(d["label.sim_state"].values)


def test_every_recorded_subtask_replays_and_a_moved_target_fails(
    panda_joint_dataset: Path,
) -> None:
    meta = read_rain_meta(panda_joint_dataset)
    with open_scene(panda_joint_dataset, meta.action_space) as scene:
        assert isinstance(scene._ctl, JointPositionController)
        for ep in range(2):
            actions, states = _episode(panda_joint_dataset, ep)
            for s in meta.episode_subtasks(ep):
                judge = Judge(s.action_type, s.target, s.held_object)
                seg = actions[s.start : s.end + 1]
                out = replay_actions(scene, states[s.start], seg, judge,
                                     space=meta.action_space, method="recorded")  # fmt: skip
                assert out.success, (ep, s)
                assert out.steps == len(seg) and out.ik_failures == 0
                assert out.max_tracking_error < 0.005  # m, TCP vs FK of the joint targets
                scene.set_state(states[s.start])
                if s.action_type == "grasp":  # the object 6 cm sideways: closes on air
                    adr = scene.sim.model.joint(f"{s.target}_free").qposadr[0]
                    scene.sim.data.qpos[adr + 1] += 0.06
                else:  # the plate 12 cm away
                    scene.sim.data.mocap_pos[scene.sim.model.body(s.target).mocapid[0], 0] += 0.12
                scene.sim.forward()
                bad = replay_actions(scene, scene.get_state(), seg, judge,
                                     space=meta.action_space)  # fmt: skip
                assert not bad.success, (ep, s)
