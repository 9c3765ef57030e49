"""The EE-delta controller replays recorded actions into the recorded outcome."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from dataset_tools.rain_meta import read_rain_meta
from examples.controller import EEDeltaController
from examples.sim import TabletopSim
from rrs.core.errors import ConfigError


def _episodes(root: Path):
    table = pq.read_table(next((root / "data").rglob("*.parquet"))).to_pandas()
    return table.groupby("episode_index")


def test_replaying_recorded_actions_repeats_each_demo(demo_dataset: Path) -> None:
    meta = read_rain_meta(demo_dataset)
    with TabletopSim() as sim:
        for ep, d in _episodes(demo_dataset):
            sim.set_state(np.asarray(d.iloc[0]["label.sim_state"]))
            reports = EEDeltaController(sim).run(np.stack(d["action"].values))
            assert all(r.ik_converged for r in reports)
            # free-space tracking within 2 mm; pushing the drawer shut up to 1 cm into contact
            assert max(r.tracking_error for r in reports) < 0.01
            for s in meta.episode_subtasks(int(ep)):
                if s.action_type != "grasp":
                    assert sim.subtask_done(s.action_type, s.target, s.held_object), (ep, s)


def test_replayed_joints_stay_near_the_recorded_ones(demo_dataset: Path) -> None:
    """The IK's nullspace posture is the demonstrator's, so the redundant arm's joints follow
    the recorded ones, not only its TCP (with the warm start as the posture: max 0.49 rad,
    mean 0.10 rad on these episodes; a policy reading the joint state then leaves its data)."""
    dev = []
    with TabletopSim() as sim:
        for _, d in _episodes(demo_dataset):
            sim.set_state(np.asarray(d.iloc[0]["label.sim_state"]))
            c = EEDeltaController(sim)
            states = np.stack(d["observation.state"].values)
            for k, a in enumerate(np.stack(d["action"].values)[:-1]):
                c.step(a)
                dev.append(np.abs(sim.arm_q - states[k + 1][:7]).max())
    assert max(dev) < 0.35 and float(np.mean(dev)) < 0.05


def test_a_displaced_object_makes_the_replay_fail(demo_dataset: Path) -> None:
    meta = read_rain_meta(demo_dataset)
    ep, d = next(iter(_episodes(demo_dataset)))
    grasp, release = meta.episode_subtasks(int(ep))[:2]
    with TabletopSim() as sim:
        sim.set_state(np.asarray(d.iloc[0]["label.sim_state"]))
        adr = sim.model.joint(f"{grasp.target}_free").qposadr[0]
        sim.data.qpos[adr + 1] += 0.08  # 8 cm sideways: the recorded grasp closes on air
        sim.forward()
        EEDeltaController(sim).run(np.stack(d["action"].values))
        assert not sim.subtask_done("release", release.target, release.held_object)


def test_bad_action_is_rejected(demo_dataset: Path) -> None:
    with TabletopSim() as sim:
        c = EEDeltaController(sim)
        with pytest.raises(ConfigError, match="7 finite"):
            c.step(np.array([0.0, np.nan, 0, 0, 0, 0, 1]))


def test_a_blocked_downward_command_cannot_wind_the_commanded_pose_up() -> None:
    """Pressing on the table for 2 s keeps the commanded z within the bound; up acts at once."""
    from examples.controller import MAX_DRIFT
    from examples.tasks import sample_layout

    with TabletopSim() as sim:
        sim.reset(sample_layout(np.random.default_rng(0)))
        c = EEDeltaController(sim)
        down = np.array([0.0, 0.0, -0.4, 0.0, 0.0, 0.0, -1.0])  # 2 cm per frame
        c.run(np.tile(down, (40, 1)))
        measured = sim.ee_pose()[0]
        assert measured[2] < 0.06  # it reached the table and stayed there ...
        # ... without wind-up: at most the bound plus one frame's delta below the TCP
        assert c.commanded_pose[0][2] >= measured[2] - MAX_DRIFT - 0.02 - 1e-9
        up = np.array([0.0, 0.0, 0.4, 0.0, 0.0, 0.0, -1.0])
        c.run(np.tile(up, (3, 1)))  # 6 cm commanded up: the TCP follows immediately
        assert sim.ee_pose()[0][2] > measured[2] + 0.03


def test_drift_bound_is_a_projection_onto_the_ball() -> None:
    from examples.controller import bound_drift

    m = np.array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(bound_drift(m + [0, 0, -0.5], m, 0.02), m + [0, 0, -0.02])
    np.testing.assert_allclose(bound_drift(m + [0.01, 0, 0], m, 0.02), m + [0.01, 0, 0])
    with TabletopSim() as sim, pytest.raises(ConfigError, match="max_drift"):
        EEDeltaController(sim, max_drift=0.0)
    with TabletopSim() as sim, pytest.raises(ConfigError, match="posture has shape"):
        EEDeltaController(sim, posture=np.zeros(6))
