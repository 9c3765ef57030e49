"""``rrs annotate`` and ``rrs inspect``: thin wrappers that build a config and call the library.

Registered in :data:`rrs.cli.COMMANDS`; heavy imports happen inside the command functions.
"""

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
from rrs.cli.robot_options import add_robot_options, robot_from_args


def cmd_annotate(args: argparse.Namespace) -> Any:
    """``rrs annotate``: label a LeRobot dataset for RAIN."""
    from annotators.annotate import AnnotateConfig, annotate
    from annotators.ee_pose import EESource
    from annotators.labels import LabelParams
    from annotators.mask_stage import MaskMode
    from annotators.progress import ProgressParams
    from dataset_tools.engine import Engine

    ee = EESource(
        kind="state" if args.ee_from_state is not None else "fk",
        state_offset=args.ee_from_state or 0,
    )
    labels = LabelParams(
        chunk=args.chunk,
        plan=args.plan,
        progress=ProgressParams(alpha=args.alpha, completion_window=args.completion_window),
    )
    cfg = AnnotateConfig(
        src=Path(args.src),
        out=Path(args.out),
        registry=args.registry,
        boxes=args.boxes,
        robot=robot_from_args(args),
        action_space=args.action_space,
        ee=ee,
        labels=labels,
        subtask_source=args.subtasks,
        mask_mode=MaskMode.TRACK if args.replace_segmentation else MaskMode.AUTO,
        mask_tracker=args.mask_tracker,
        sam2_path=args.sam2_path,
        naming_view=args.naming_view,
        overwrite=args.overwrite,
        progress=not args.quiet,
        engine=Engine(kind=args.engine, workers=args.workers, ray_address=args.ray_address),
    )
    summary = annotate(cfg)
    print(summary.to_text())
    return summary


def register_annotate(sub: Any) -> None:
    """Add ``rrs annotate`` to the subcommand parsers ``sub``."""
    p = sub.add_parser(
        "annotate",
        help="add RAIN labels (subtasks, masks, progress, plans, chunks) to a LeRobot dataset",
    )
    p.add_argument("src", help="source LeRobot v3 dataset (never modified)")
    add_out_option(p)
    p.add_argument("--registry", help="task registry file (YAML/JSON) or preset name (tabletop)")
    p.add_argument("--boxes", help="file of seed boxes for cameras without segmentation")
    add_robot_options(p)
    p.add_argument(
        "--ee-from-state",
        type=int,
        metavar="OFFSET",
        help="read the EE pose from observation.state[OFFSET:OFFSET+6] "
        "(position + axis-angle) instead of forward kinematics",
    )
    p.add_argument("--alpha", type=float, default=10.0, help="S_dist alpha, 1/m (default 10)")
    p.add_argument(
        "--completion-window",
        type=float,
        default=0.45,
        help="seconds before a subtask end with completion 1 (default 0.45: the scripted "
        "demonstrator's pause after an interaction)",
    )
    p.add_argument("--chunk", type=int, default=16, help="action chunk length H (default 16)")
    p.add_argument("--plan", type=int, default=8, help="plan waypoints N (default 8)")
    p.add_argument(
        "--subtasks",
        choices=("auto", "events", "meta"),
        default="auto",
        help="segment from gripper events, or use SRC's subtask table; default 'auto': the "
        "table when SRC records one with named targets and no --registry is given",
    )
    p.add_argument(
        "--mask-tracker",
        default="opencv",
        help="'opencv' (colour/shape template, default), 'sam2' (needs --sam2-path) or "
        "module:attr of a plug-in tracker",
    )
    p.add_argument(
        "--sam2-path",
        metavar="DIR",
        help="local SAM 2 checkpoint (Sam2VideoModel/Sam2VideoProcessor.save_pretrained of "
        "e.g. facebook/sam2.1-hiera-tiny) for --mask-tracker sam2",
    )
    p.add_argument(
        "--naming-view",
        metavar="VIEW",
        help="tracked camera whose masks name unnamed grasp/release targets "
        "(default: the one with the most seed boxes)",
    )
    p.add_argument(
        "--replace-segmentation",
        action="store_true",
        help="track seeded cameras even where simulator segmentation exists",
    )
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    add_engine_options(p)
    add_overwrite_option(p)
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_annotate)


def cmd_inspect(args: argparse.Namespace) -> Any:
    """``rrs inspect``: draw an episode's labels."""
    from annotators.inspection import InspectConfig, inspect_episode

    cfg = InspectConfig(
        dataset=Path(args.dataset),
        episode=args.episode,
        out=Path(args.out),
        frames=tuple(args.frames) if args.frames else None,
        scale=args.scale,
        video=not args.no_video,
    )
    summary = inspect_episode(cfg)
    print(summary.to_text())
    return summary


def register_inspect(sub: Any) -> None:
    """Add ``rrs inspect`` to the subcommand parsers ``sub``."""
    p = sub.add_parser("inspect", help="draw an annotated episode: masks, plans, timeline")
    p.add_argument("dataset", help="annotated dataset")
    p.add_argument("--episode", type=int, required=True)
    p.add_argument(
        "--frames",
        type=int,
        nargs="+",
        help="episode-local frames to draw (default: start, interaction and end of every subtask)",
    )
    add_out_option(p, help="output directory")
    p.add_argument("--scale", type=int, default=4, help="image upscaling factor (default 4)")
    p.add_argument("--no-video", action="store_true", help="skip the episode MP4")
    add_json_option(p)
    p.set_defaults(func=cmd_inspect)
