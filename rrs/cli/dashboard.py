"""``rrs dashboard`` and ``rrs run``: argument parsing only (the server loads in the command)."""

from __future__ import annotations

import argparse
from typing import Any

from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option

_ROBOT = ("panda", "so101")


def act_options(*, positional: bool) -> ConfigOptions:
    """The fields of :class:`rrs.dashboard.config.ActConfig` as options."""
    from rrs.dashboard.config import CLICK_MASKS, POLICIES, ActConfig

    ckpt = Flag("checkpoint", nargs="?", help="trained RAIN directory (rrs train --out)") \
        if positional else Flag(metavar="DIR")  # fmt: skip
    arm = Flag("--arm" if positional else "--robot", choices=_ROBOT,
               help="the embedded MuJoCo arm: panda or so101 (default: panda)")  # fmt: skip
    exclude = {"fps": "rrs run: as fast as it can"} if positional else {}
    return ConfigOptions(ActConfig, exclude=exclude, flags={
        "checkpoint": ckpt, "policy": Flag(choices=POLICIES), "robot": arm,
        "split": Flag(metavar="SPLIT"), "resolution": Flag(metavar="PX"),
        "seed": Flag(metavar="N"), "episode": Flag(metavar="N"),
        "click_masks": Flag(choices=CLICK_MASKS), "sam2_path": Flag(metavar="DIR")})  # fmt: skip


def dashboard_options() -> ConfigOptions:
    """The fields of :class:`rrs.dashboard.config.DashboardConfig` as options."""
    from rrs.dashboard.config import DashboardConfig

    return ConfigOptions(DashboardConfig, exclude={"act": "the Act options (--checkpoint ...)"},
                         flags={"dataset": Flag(metavar="DIR"),
                                "registry": Flag(metavar="NAME|FILE")})  # fmt: skip


def cmd_dashboard(args: argparse.Namespace) -> Any:
    """``rrs dashboard``: serve the Act and Label pages until Ctrl-C."""
    from rrs.dashboard.server import serve

    act = act_options(positional=False).build(args)
    opens = args.checkpoint or act.policy == "mask-servo"
    serve(dashboard_options().build(args, act=act if opens else None))
    return None


def cmd_run(args: argparse.Namespace) -> Any:
    """``rrs run CHECKPOINT --robot sim``: the Act loop headless."""
    from rrs.dashboard.headless import run_headless

    click = None if args.click is None else (args.click[0], int(args.click[1]), int(args.click[2]))
    summary = run_headless(act_options(positional=True).build(args), steps=args.steps,
                           click=click)  # fmt: skip
    print(summary.to_text())
    return summary


def register_dashboard(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs dashboard``."""
    dashboard_options().add(p)
    act_options(positional=False).add(p)
    p.set_defaults(func=cmd_dashboard)


def register_run(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs run``."""
    act_options(positional=True).add(p)
    p.add_argument("--robot", dest="robot_kind", choices=("sim",), default="sim",
                   help="the robot: sim, the embedded MuJoCo scene (--arm picks it); a real "
                   "arm plugs in through lerobot's Robot (docs/lerobot-robot.md)")
    p.add_argument("--steps", type=int, default=400, help="most actions to run (default 400)")
    p.add_argument("--click", nargs=3, metavar=("VIEW", "X", "Y"),
                   help="click-to-act first: the first subtask targets the object at pixel X Y "
                   "of camera VIEW")
    add_json_option(p)
    p.set_defaults(func=cmd_run)
