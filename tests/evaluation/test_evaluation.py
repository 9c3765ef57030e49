"""The env adapter, closed- and open-loop evaluation on a few-step checkpoint, and the table."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from examples import scene
from examples.demo_rig import get_rig
from examples.demonstrator import Demonstrator
from examples.evaluation.closed_loop import EpisodeResult, SplitResult, evaluate_split, run_episode
from examples.evaluation.env import EpisodeEnded, SimEnv
from examples.evaluation.open_loop import collect_samples, open_loop_errors
from examples.evaluation.splits import Split, load_split
from examples.evaluation.success import Outcome
from examples.evaluation.table import TableRow, plot_table, read_table, write_table
from examples.joint_controller import JointPositionController
from rain_model.policy import PolicyOutput
from rain_model.runner import SubtaskSpec
from rrs.cli import main
from rrs.core.errors import ConfigError

ID = load_split("id")


def _short(split: Split, n: int, steps: int) -> Split:
    eps = tuple(replace(e, max_env_steps=steps) for e in split.episodes[:n])
    return Split(split.name, split.description, eps)


def test_masks_are_the_segmentation_of_the_registry_target(sim):
    env = SimEnv(sim, render_size=48)
    env.reset(ID.episodes[0])
    obs = env.observe()
    assert obs["observation.images.agentview"].shape == (48, 48, 3)
    for spec in ID.episodes[0].registry:
        masks = env.target_masks(SubtaskSpec(spec.action_type, spec.target))
        ids = sim.render("agentview", 48).instances
        np.testing.assert_array_equal(masks["agentview"], ids == scene.INSTANCE_IDS[spec.target])
        assert masks["agentview"].sum() > 0  # objects and plates are in view at the start
    assert env.subtasks_reached == 1 and env.queries == 2


def test_replaying_the_demonstration_succeeds_at_its_goal(sim):
    """The scripted actions through the env's controller reach the goal: SUCCESS, early."""
    e = ID.episodes[0]
    ep = Demonstrator(sim, render_size=None).run(e.task, e.layout)
    env = SimEnv(sim, render_size=32)
    env.reset(e)
    with pytest.raises(EpisodeEnded):
        for a in ep.actions:
            env.step(a)
    assert env.outcome is Outcome.SUCCESS
    assert env.env_steps < len(ep.actions)  # judged every step: ends at the first success


def test_joint_targets_replay_through_the_joint_controller_to_the_goal(sim):
    """A policy trained on ``--action-space joint`` data is executed by joint position
    control: the demonstration's joint targets reach the goal through the env."""
    space = get_rig("panda").action_space("joint")
    e = ID.episodes[0]
    ep = Demonstrator(sim, render_size=None, action_space=space).run(e.task, e.layout)
    assert ep.actions.shape[1] == 8  # 7 joint targets (rad) + gripper width
    env = SimEnv(sim, render_size=32, action_space=space)
    assert isinstance(env.controller, JointPositionController)
    env.reset(e)
    with pytest.raises(EpisodeEnded):
        for a in ep.actions:
            env.step(a)
    assert env.outcome is Outcome.SUCCESS and env.env_steps < len(ep.actions)


@pytest.mark.parametrize("kind", ["ee_delta", "joint"])
def test_retreat_lifts_the_hand_straight_up_in_either_action_space(sim, kind):
    """10 lift frames of 5 mm raise the TCP 5 cm, x and y kept."""
    env = SimEnv(sim, render_size=32, action_space=get_rig("panda").action_space(kind))
    env.reset(ID.episodes[0])
    p0 = sim.ee_pose()[0]
    env.retreat(hold_steps=2, lift_steps=10, lift_m=0.005)
    d = sim.ee_pose()[0] - p0
    assert env.env_steps == 12
    assert abs(d[2] - 0.05) < 0.005 and np.hypot(d[0], d[1]) < 0.003, d


def test_closed_loop_rollouts_are_seeded_and_respect_the_budget(checkpoint, sim):
    from rain_model.policy import RainPolicy

    policy = RainPolicy.from_pretrained(checkpoint)
    split = _short(ID, 2, 24)
    res = evaluate_split(policy, split, sim=sim, render_size=32)
    assert len(res.episodes) == 2
    for r in res.episodes:
        # 5 training steps on a random encoder do not solve a place task in 24 actions: a
        # SUCCESS here would be the judge's error
        assert r.outcome in (Outcome.TIMEOUT, Outcome.STOPPED) and not r.success
        if r.outcome is Outcome.TIMEOUT:
            assert r.env_steps == 24
        assert r.env_steps <= 24 + 10 and r.policy_queries >= 1
        assert r.env_steps <= 8 * r.policy_queries + 10  # 8 actions per chunk (+ settle)
    assert res.success_rate == 0.0 and sum(res.outcomes().values()) == 2
    again = run_episode(policy, SimEnv(sim, render_size=32), split.episodes[0])
    assert again == res.episodes[0]  # the episode seed fixes the flow noise


def test_success_rate_counts_only_successes():
    def ep(i: int, outcome: Outcome) -> EpisodeResult:
        return EpisodeResult(f"e{i}", "id", outcome, 10, 2, 0)

    kinds = (Outcome.SUCCESS, Outcome.WHOLE_TASK, Outcome.SUCCESS, Outcome.STOPPED, Outcome.TIMEOUT)
    res = SplitResult("id", tuple(ep(i, o) for i, o in enumerate(kinds)))
    assert res.success_rate == pytest.approx(2 / 5)  # WHOLE_TASK reached the goal, not a success
    assert res.outcomes() == {"success": 2, "whole_task": 1, "stopped": 1, "timeout": 1}
    assert SplitResult("id", ()).success_rate == 0.0


def test_open_loop_errors_against_the_demonstration(sim):
    split = _short(load_split("task"), 1, 999)  # 2 subtasks of place_two's second half
    samples = collect_samples(split, sim=sim, render_size=32, stride=10)
    assert {s.action_type for s in samples} == {"grasp", "release"}
    for s in samples:
        assert s.chunk.shape == (16, 7) and s.valid.dtype == bool
        if s.action_type == "grasp":  # interaction point: the TCP at the closing frame
            assert s.interaction_point[2] < 0.05
        assert s.masks["agentview"].shape == (32, 32)
    by_state = {s.observation["observation.state"].tobytes(): s for s in samples}
    assert len(by_state) == len(samples)

    class Exact:
        def __init__(self, offset):
            self.offset = offset

        def predict(self, observation, action_type, masks=None, *, seed=None):
            s = by_state[observation["observation.state"].tobytes()]
            plan = np.tile(s.interaction_point + [self.offset, 0, 0], (8, 1))
            return PolicyOutput(s.chunk + self.offset, plan, 0.0, 0.0, 0.0)

    exact = open_loop_errors(Exact(0.0), "task", samples)  # type: ignore[arg-type]
    assert exact.interaction_error_m == 0.0 and exact.chunk_mae == 0.0
    off = open_loop_errors(Exact(0.03), "task", samples)  # type: ignore[arg-type]
    assert off.interaction_error_m == pytest.approx(0.03)
    assert off.chunk_mae == pytest.approx(0.03, rel=1e-5)


def test_table_is_parsed_back_and_plotted(tmp_path):
    splits = ["id", "object", "layout", "task"]
    rows = [
        TableRow(
            "plain",
            dict(zip(splits, (1, 0, 2, 0), strict=True)),
            dict.fromkeys(splits, 6),
            {"id": 0.05},
            {"id": 0.2},
        ),
        TableRow("rrs", dict(zip(splits, (3, 1, 2, 1), strict=True)), dict.fromkeys(splits, 6)),
    ]
    path = write_table(tmp_path / "t.md", rows, splits, preamble="# title", epilogue="end")
    got_splits, got = read_table(path)
    assert got_splits == splits
    assert [(r.variant, dict(r.successes), dict(r.episodes)) for r in got] == [
        (r.variant, r.successes, r.episodes) for r in rows
    ]
    assert got[1].average(splits) == pytest.approx((3 + 1 + 2 + 1) / 24)
    text = path.read_text()
    assert "| plain | id | 5.00 | 0.2000 |" in text and text.endswith("end\n")
    png = plot_table(tmp_path / "t.png", rows, splits)
    assert Image.open(png).size[0] > 200


def test_rrs_eval_command_writes_json(checkpoint, tmp_path):
    split = _short(load_split("task"), 1, 16)
    (tmp_path / "s.json").write_text(split.to_json())
    out = tmp_path / "eval.json"
    rc = main(["eval", str(checkpoint), "--split", str(tmp_path / "s.json"), "--render-size",
               "32", "--quiet", "--json", str(out), "--table", str(tmp_path / "t.md")])  # fmt: skip
    assert rc == 0
    res = json.loads(out.read_text())["results"][checkpoint.name]
    entry = next(iter(res.values()))
    assert entry["episodes"] == 1 and entry["per_episode"][0]["env_steps"] <= 16 + 10
    assert read_table(tmp_path / "t.md")[1][0].episodes == {str(tmp_path / "s.json"): 1}


def test_rrs_eval_rejects_a_non_checkpoint_and_an_unknown_split(checkpoint, tmp_path, capsys):
    assert main(["eval", str(tmp_path), "--split", "id"]) == 2
    assert "not a RAIN checkpoint" in capsys.readouterr().err
    assert main(["eval", str(checkpoint), "--split", "bogus"]) == 2
    assert "choose one of" in capsys.readouterr().err


def test_ablation_trains_every_variant_with_one_seed_and_budget(tmp_path):
    from examples.ablation import AblationConfig, plan_commands

    cfg = AblationConfig(out=str(tmp_path), episodes=4, seed=3, stage1_steps=7, stage2_steps=5)
    cmds = [argv for _, argv in plan_commands(cfg)]
    assert [c[0] for c in cmds] == ["demo-data", "annotate", "augment", "augment",
                                    "train", "train", "train", "eval"]  # fmt: skip
    trains = [c for c in cmds if c[0] == "train"]
    assert [c[1].rsplit("/", 1)[1] for c in trains] == ["plain", "linear", "rrs"]
    for c in trains:
        opts = {c[i]: c[i + 1] for i in range(len(c) - 1) if c[i].startswith("--")}
        assert (opts["--seed"], opts["--stage1-steps"], opts["--stage2-steps"]) == ("3", "7", "5")
    assert [c[c.index("--method") + 1] for c in cmds if c[0] == "augment"] == ["linear", "rrs"]
    assert all(str(tmp_path / "runs" / v) in cmds[-1] for v in ("plain", "linear", "rrs"))
    assert "--action-space" not in cmds[0]  # EE deltas, the demo's default
    joint = plan_commands(AblationConfig(out=str(tmp_path), action_space="joint", image_shift=2))
    assert joint[0][1][joint[0][1].index("--action-space") + 1] == "joint"
    assert all(c[c.index("--image-shift") + 1] == "2" for _, c in joint if c[0] == "train")
    assert all("--image-shift" not in c for c in trains)
    dart = plan_commands(AblationConfig(out=str(tmp_path), action_space="joint", episodes=8,
                                        joint_noise=0.03, noisy_copies=3, cache_frames=24000))
    demo = dart[0][1]
    assert (demo[demo.index("--joint-noise") + 1], demo[demo.index("--noisy-copies") + 1],
            demo[demo.index("--episodes") + 1]) == ("0.03", "3", "8")  # fmt: skip
    assert all(c[c.index("--cache-frames") + 1] == "24000" for _, c in dart if c[0] == "train")
    assert all("--joint-noise" not in c and "--cache-frames" not in c for c in cmds)
    with pytest.raises(ConfigError, match="--action-space joint"):
        AblationConfig(out=str(tmp_path), joint_noise=0.03)
    with pytest.raises(ConfigError, match="ee_delta"):  # the message lists the choices
        AblationConfig(out=str(tmp_path), action_space="joint_absolute")


def test_ablation_seeds_can_share_one_datasets_directory(tmp_path):
    from examples.ablation import AblationConfig, plan_commands

    shared = tmp_path / "seed0" / "data"
    cfg = AblationConfig(out=str(tmp_path / "seed1"), seed=1, data=str(shared))
    plan = plan_commands(cfg)
    made = [Path(target) for target, argv in plan if argv[0] in ("demo-data", "annotate",
                                                                 "augment")]  # fmt: skip
    assert made == [shared / "demo", shared / "plain", shared / "linear", shared / "rrs"]
    trains = [argv for _, argv in plan if argv[0] == "train"]
    assert [t[1] for t in trains] == [str(shared / v) for v in ("plain", "linear", "rrs")]
    assert all(t[t.index("--out") + 1].startswith(str(tmp_path / "seed1" / "runs"))
               and t[t.index("--seed") + 1] == "1" for t in trains)  # fmt: skip


def test_ablation_report_keeps_variant_order_and_parses_back(tmp_path):
    from examples.ablation import AblationConfig, AblationSummary, _report

    entry = {"successes": 1, "episodes": 6, "outcomes": {}, "interaction_error_m": 0.1,
             "chunk_mae": 0.2}  # fmt: skip
    order = ("rrs", "linear", "plain")
    results = {v: {"id": dict(entry, successes=k)} for k, v in enumerate(order)}
    ev = {"checkpoints": {v: v for v in results}, "splits": ["id"], "results": results,
          "seconds": 1.0}  # fmt: skip
    (tmp_path / "eval.json").write_text(json.dumps(ev))
    cfg = AblationConfig(out=str(tmp_path))
    cmds = [{"command": "rrs eval x", "step": "eval", "seconds": 2.0, "skipped": False}]
    text = _report(cfg, AblationSummary(out=str(tmp_path), commands=cmds))
    splits, rows = read_table(tmp_path / "ablation.md")
    assert splits == ["id"] and [r.variant for r in rows] == ["plain", "linear", "rrs"]
    assert [r.successes["id"] for r in rows] == [2, 1, 0]
    assert "rrs eval x" in text and json.loads((tmp_path / "ablation.json").read_text())
