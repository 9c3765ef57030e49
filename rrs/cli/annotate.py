"""``rrs annotate`` and ``rrs inspect``: thin wrappers that build a config and call the library.

Registered in :data:`rrs.cli.COMMANDS`; heavy imports happen inside the command functions.
"""

from __future__ import annotations

import argparse
from typing import Any

from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option, add_quiet_option, engine_options
from rrs.cli.robot_options import add_robot_options, robot_from_args


def annotate_options() -> tuple[ConfigOptions, ...]:
    """The config fields ``rrs annotate`` exposes: its own, the label sizes and progress
    parameters, and the engine."""
    from annotators.annotate import SUBTASK_SOURCES, AnnotateConfig
    from annotators.labels import LabelParams
    from annotators.progress import ProgressParams

    return (
        ConfigOptions(AnnotateConfig, exclude={
            "robot": "--robot and its field options", "action_space": "--action-space",
            "ee": "--ee-from-state", "labels": "--chunk, --plan, --alpha, --completion-window",
            "gripper": "the Python API (thresholds relative to the gripper's range)",
            "observe_gripper_range": "--gripper-open/--gripper-closed (given: the range)",
            "motion": "the Python API (arm-hold thresholds)",
            "mask_mode": "--replace-segmentation", "progress": "--quiet",
            "propagation": "the Python API (how a hand camera's projected objects are masked)",
            "engine": "--engine, --workers, --ray-address"},
            flags={"src": Flag("src", help="source LeRobot v3 dataset (never modified)"),
                   "out": Flag(metavar="DIR"), "subtask_source": Flag("--subtasks",
                                                                      choices=SUBTASK_SOURCES),
                   "sam2_path": Flag(metavar="DIR"), "naming_view": Flag(metavar="VIEW"),
                   "registry": Flag(metavar="FILE|PRESET"), "boxes": Flag(metavar="FILE"),
                   "cameras": Flag(metavar="FILE")}),
        ConfigOptions(LabelParams, exclude={"progress": "--alpha, --completion-window"},
                      flags={"chunk": Flag(metavar="H"), "plan": Flag(metavar="N")}),
        ConfigOptions(ProgressParams, flags={"alpha": Flag(metavar="1/M"),
                                             "completion_window": Flag(metavar="S")}),
        engine_options(),
    )  # fmt: skip


def cmd_annotate(args: argparse.Namespace) -> Any:
    """``rrs annotate``: label a LeRobot dataset for RAIN."""
    from annotators.annotate import annotate
    from annotators.ee_pose import EESource
    from annotators.mask_stage import MaskMode

    own, labels, progress, engine = annotate_options()
    ee = EESource(
        kind="state" if args.ee_from_state is not None else "fk",
        state_offset=args.ee_from_state or 0,
    )
    cfg = own.build(
        args, robot=robot_from_args(args), action_space=args.action_space, ee=ee,
        labels=labels.build(args, progress=progress.build(args)),
        mask_mode=MaskMode.TRACK if args.replace_segmentation else MaskMode.AUTO,
        progress=not args.quiet, engine=engine.build(args),
        observe_gripper_range=args.gripper_open is None and args.gripper_closed is None,
    )  # fmt: skip
    summary = annotate(cfg)
    print(summary.to_text())
    return summary


def register_annotate(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs annotate`` to its parser ``p``."""
    for options in annotate_options():
        options.add(p)
    add_robot_options(p)
    p.add_argument(
        "--ee-from-state",
        type=int,
        metavar="OFFSET",
        help="read the EE pose from observation.state[OFFSET:OFFSET+6] "
        "(position + axis-angle) instead of forward kinematics",
    )
    p.add_argument(
        "--replace-segmentation",
        action="store_true",
        help="track seeded cameras even where simulator segmentation exists",
    )
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_annotate)


def inspect_options() -> ConfigOptions:
    """The config fields ``rrs inspect`` exposes."""
    from annotators.inspection import InspectConfig

    return ConfigOptions(InspectConfig, exclude={"overlays": "the Python API (the plan)",
                                                 "video": "--no-video"},
                         flags={"dataset": Flag("dataset", help="annotated dataset"),
                                "out": Flag(metavar="DIR")})  # fmt: skip


def cmd_inspect(args: argparse.Namespace) -> Any:
    """``rrs inspect``: draw an episode's labels."""
    from annotators.inspection import inspect_episode

    summary = inspect_episode(inspect_options().build(args, video=not args.no_video))
    print(summary.to_text())
    return summary


def register_inspect(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs inspect`` to its parser ``p``."""
    inspect_options().add(p)
    p.add_argument("--no-video", action="store_true", help="skip the episode MP4")
    add_json_option(p)
    p.set_defaults(func=cmd_inspect)


def propose_options() -> ConfigOptions:
    """The config fields ``rrs propose-boxes`` exposes."""
    from annotators.box_proposals import DETECTORS
    from annotators.propose import ProposeConfig

    return ConfigOptions(ProposeConfig, flags={
        "dataset": Flag("dataset", help="LeRobot dataset whose frames are read"),
        "registry": Flag(metavar="FILE|PRESET"), "out": Flag(metavar="FILE"),
        "detector": Flag(metavar="|".join(DETECTORS) + "|MODULE:ATTR"),
        "detector_path": Flag(metavar="DIR"), "views": Flag(metavar="VIEW"),
        "episodes": Flag(metavar="E")})  # fmt: skip


def cmd_propose_boxes(args: argparse.Namespace) -> Any:
    """``rrs propose-boxes``: seed boxes proposed by a detector, for the user to check."""
    from annotators.propose import propose_boxes

    summary = propose_boxes(propose_options().build(args))
    print(summary.to_text())
    return summary


def register_propose_boxes(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs propose-boxes`` to its parser ``p``."""
    propose_options().add(p)
    add_json_option(p)
    p.set_defaults(func=cmd_propose_boxes)
