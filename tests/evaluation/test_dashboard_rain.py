"""A RAIN checkpoint behind the dashboard's loop: ``rrs run CHECKPOINT --robot sim`` runs it
on the embedded scene; a checkpoint of other cameras is refused by name."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rrs.cli import main
from rrs.core.errors import ConfigError
from rrs.dashboard.config import ActConfig
from rrs.dashboard.live import open_live


def test_rrs_run_drives_the_checkpoint_on_the_simulated_robot(checkpoint: Path,
                                                             tmp_path: Path) -> None:  # fmt: skip
    out = tmp_path / "run.json"
    code = main(["run", str(checkpoint), "--robot", "sim", "--steps", "12", "--resolution", "64",
                 "--json", str(out)])  # fmt: skip
    assert code == 0
    summary = json.loads(out.read_text())
    # a briefly trained checkpoint may switch at once: it ran out of steps or finished
    assert summary["env_steps"] == 12 or summary["subtasks_completed"] == 2
    assert len(summary["switches"]) == summary["subtasks_completed"]
    assert summary["subtasks"] == 2 and len(summary["tcp"]) == 3


def test_the_live_loop_feeds_the_policy_the_targets_mask(checkpoint: Path) -> None:
    live = open_live(ActConfig(checkpoint=str(checkpoint), resolution=64))
    try:
        from rain_model.policy import RainPolicy

        assert isinstance(live.policy, RainPolicy)
        tick = live.runner.tick(live.env)
        assert tick.queried and live.runner.last_output is not None
        assert live.runner.last_output.plan.shape[1] == 3
        assert live.runner.last_masks["agentview"].sum() > 3  # the registry target's mask
    finally:
        live.close()


def test_a_checkpoint_for_other_cameras_is_refused(checkpoint: Path) -> None:
    with pytest.raises(ConfigError, match="reads cameras .* the so101 scene has"):
        open_live(ActConfig(checkpoint=str(checkpoint), robot="so101", resolution=64))
    assert main(["run", str(checkpoint), "--arm", "so101", "--steps", "2"]) == 2
