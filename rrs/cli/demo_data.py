"""``rrs demo-data``: scripted MuJoCo demonstrations -> LeRobot v3 dataset."""

from __future__ import annotations

import argparse
from typing import Any

from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option, add_quiet_option, engine_options


def demo_data_options() -> tuple[ConfigOptions, ...]:
    """The config fields ``rrs demo-data`` exposes: its own and the engine's."""
    from examples.demo_data import DemoDataConfig
    from examples.demo_rig import ACTION_SPACES
    from examples.operator import OPERATORS

    return (
        ConfigOptions(DemoDataConfig, exclude={
            "max_attempts": "the Python API (attempts per episode, 5)",
            "progress": "--quiet", "engine": "--engine, --workers, --ray-address"},
            flags={"out": Flag(metavar="DIR"),
                   "action_space": Flag(choices=ACTION_SPACES),
                   "families": Flag(metavar="FAMILY"), "joint_noise": Flag(metavar="RAD"),
                   "noise_tau": Flag(metavar="S"), "noisy_copies": Flag(metavar="K"),
                   "operator": Flag(choices=OPERATORS)}),
        engine_options(),
    )  # fmt: skip


def cmd_demo_data(args: argparse.Namespace) -> Any:
    """``rrs demo-data``: scripted MuJoCo demonstrations -> LeRobot v3 dataset."""
    from examples.demo_data import generate

    own, engine = demo_data_options()
    summary = generate(own.build(args, progress=not args.quiet, engine=engine.build(args)))
    print(summary.to_text())
    return summary


def register_demo_data(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs demo-data`` to its parser ``p``."""
    for options in demo_data_options():
        options.add(p)
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_demo_data)
