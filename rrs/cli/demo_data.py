"""``rrs demo-data``: scripted MuJoCo demonstrations -> LeRobot v3 dataset."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rrs.cli.options import (
    add_engine_options,
    add_json_option,
    add_out_option,
    add_overwrite_option,
    add_quiet_option,
)


def cmd_demo_data(args: argparse.Namespace) -> Any:
    """``rrs demo-data``: scripted MuJoCo demonstrations -> LeRobot v3 dataset."""
    from dataset_tools.engine import Engine
    from examples.demo_data import DemoDataConfig, generate

    cfg = DemoDataConfig(
        out=Path(args.out), episodes=args.episodes, seed=args.seed, resolution=args.resolution,
        families=tuple(args.families) if args.families else (),
        overwrite=args.overwrite, progress=not args.quiet, robot=args.robot,
        action_space=args.action_space, like_recording=args.like_recording,
        joint_noise=args.joint_noise, noise_tau=args.noise_tau, noisy_copies=args.noisy_copies,
        engine=Engine(kind=args.engine, workers=args.workers, ray_address=args.ray_address),
    )  # fmt: skip
    summary = generate(cfg)
    print(summary.to_text())
    return summary


def register_demo_data(sub: Any) -> None:
    """Add ``rrs demo-data`` to the subcommand parsers ``sub``."""
    from examples.demo_rig import ACTION_SPACES

    demo = sub.add_parser("demo-data", help="generate the embedded MuJoCo demonstration dataset")
    add_out_option(demo, help="output dataset directory (must not exist)")
    demo.add_argument("--episodes", type=int, default=10, help="successful episodes to write")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--resolution", type=int, default=128, help="square image size, pixels")
    demo.add_argument(
        "--families",
        nargs="+",
        default=None,
        help="task families (default: all of the robot's scene: panda place_one place_two "
        "drawer_store, so101 place_one place_two)",
    )
    demo.add_argument("--robot", default="panda",
                      help="arm in the scene: panda (default) or so101 (lerobot-record "
                           "SO-101 features: degrees, gripper.pos 0..100, 30 fps)")
    demo.add_argument("--action-space", default=None, choices=ACTION_SPACES,
                      help="recorded actions: EE-delta (LIBERO; the Panda's default) or "
                           "joint-absolute targets (the SO-101's only one)")
    demo.add_argument("--like-recording", action="store_true",
                      help="no simulator segmentation or subtask table (like a real recording);"
                           " label.sim_state and the scene stay for physics replay")
    demo.add_argument("--joint-noise", type=float, default=0.0, metavar="RAD",
                      help="DART: perturb the executed joint targets by an Ornstein-Uhlenbeck "
                           "offset of this std (rad) while the labels stay the clean plan "
                           "(Panda, --action-space joint; default 0: none)")
    demo.add_argument("--noise-tau", type=float, default=0.3, metavar="S",
                      help="correlation time of the perturbation (s, default 0.3)")
    demo.add_argument("--noisy-copies", type=int, default=0, metavar="K",
                      help="record each layout once clean and K times perturbed (default 0: "
                           "with --joint-noise every episode is perturbed)")
    demo.add_argument("--workers", type=int, default=1,
                      help="worker processes recording episodes in parallel (default 1)")
    add_engine_options(demo)
    add_overwrite_option(demo)
    add_quiet_option(demo)
    add_json_option(demo)
    demo.set_defaults(func=cmd_demo_data)
