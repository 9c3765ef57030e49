"""The ``rrs train`` entry point: option parsing, config overrides and one short run."""

from __future__ import annotations

import argparse
import json

import pytest

from rain_model.policy import RainPolicy
from rain_model.request import TrainRequest
from rrs.cli.train import add_train_arguments, main, request_from_args


def test_options_become_config_overrides():
    parser = argparse.ArgumentParser()
    add_train_arguments(parser)
    ns = parser.parse_args(
        [
            "ds",
            "--preset",
            "rain-s",
            "--output-dir",
            "out",
            "--lr",
            "3e-4",
            "--clip-path",
            "/models/clip",
            "--encoder-path",
            "/models/dino",
            "--stage1-steps",
            "10",
            "--rrs-probability",
            "0.25",
            "--cache-frames",
            "24000",
        ]
    )
    req = request_from_args(ns)
    assert (req.dataset, req.output_dir, req.preset) == ("ds", "out", "rain-s")
    cfg = req.to_config()
    assert (cfg.train.lr, cfg.train.stage1_steps, cfg.train.rrs_probability) == (3e-4, 10, 0.25)
    assert cfg.train.cache_frames == 24_000
    assert cfg.train.stage2_steps == 10_000  # untouched fields keep the preset's value
    assert cfg.model.encoder.path == "/models/dino" and cfg.model.encoder.pretrained
    assert (cfg.model.action_embedding, cfg.model.clip_path) == ("clip", "/models/clip")
    assert not TrainRequest("d", "o", random_encoder=True).to_config().model.encoder.pretrained
    with pytest.raises(SystemExit):
        parser.parse_args(["ds", "--preset", "rain-xl", "--output-dir", "o"])
    # --out is the spelling every command shares; --output-dir stays as its alias
    assert request_from_args(parser.parse_args(["ds", "--out", "o2"])).output_dir == "o2"


@pytest.mark.slow
def test_main_trains_and_writes_a_summary(small_dataset, tmp_path, capsys):
    out, summary = tmp_path / "run", tmp_path / "summary.json"
    argv = [
        str(small_dataset),
        "--preset",
        "rain-tiny",
        "--output-dir",
        str(out),
        "--stage1-steps",
        "2",
        "--stage2-steps",
        "1",
        "--rrs-probability",
        "0",
        "--json",
        str(summary),
        "--quiet",
    ]
    assert main(argv) == 0
    data = json.loads(summary.read_text())
    assert (data["steps"], data["finished"]) == (3, True)
    assert set(data["last_losses"]) == {"plandit", "progress"}
    printed = capsys.readouterr()
    assert "3 steps, finished=True" in printed.out
    assert "fit " not in printed.err  # --quiet: no progress bar (the summary stays)
    assert RainPolicy.from_pretrained(out).config.model.views == ("agentview", "wrist")


def test_every_long_command_shares_the_same_options():
    """Each command that shows progress takes --quiet and --json; each with --workers
    also takes --engine and --ray-address (the shared options of rrs.cli.options)."""
    from rrs.cli import build_parser

    commands = build_parser()._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    opts = {name: {o for a in p._actions for o in a.option_strings}
            for name, p in commands.items()}  # fmt: skip
    for name in ("demo-data", "annotate", "augment", "validate", "train", "eval", "import-mcap"):
        assert {"--quiet", "--json"} <= opts[name], name
    with_workers = {name for name, o in opts.items() if "--workers" in o}
    assert with_workers == {"demo-data", "annotate", "augment", "validate"}
    for name in with_workers:
        assert {"--engine", "--ray-address"} <= opts[name], name
    assert TrainRequest("d", "o", quiet=True).quiet
