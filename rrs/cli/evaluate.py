"""``rrs eval``, ``rrs ablate``, ``rrs ablate-report``: argument parsing only (light imports)."""

from __future__ import annotations

import argparse
from typing import Any

from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option, add_out_option, add_quiet_option


def eval_options() -> ConfigOptions:
    """The fields of :class:`examples.evaluation.evaluate.EvalRequest` as ``rrs eval``
    options."""
    from examples.demo_rig import ACTION_SPACES
    from examples.evaluation.configuration_eval import EvalRequest
    from rain_model.completion_filter import COMPLETION_FILTERS

    return ConfigOptions(EvalRequest, exclude={"progress": "--quiet"}, flags={
        "checkpoints": Flag("checkpoint", nargs="*",
                            help="trained RAIN directories (rrs train --out)"),
        "splits": Flag("--split", metavar="SPLIT",
                       help="id, object, layout, task, all, a split JSON file, or a demo "
                       "dataset directory (its own training episodes)"),
        "variants": Flag(metavar="NAME"), "render_size": Flag(metavar="PX"),
        "max_episodes": Flag(metavar="N"), "repeats": Flag(metavar="N"),
        "oracle_action_space": Flag(choices=ACTION_SPACES),
        "completion_filter": Flag(choices=COMPLETION_FILTERS)})  # fmt: skip


def cmd_eval(args: argparse.Namespace) -> Any:
    """``rrs eval CHECKPOINT... --split NAME...``."""
    from examples.evaluation.evaluate import evaluate
    from examples.evaluation.table import plot_table, write_table

    summary = evaluate(eval_options().build(args, progress=not args.quiet))
    print(summary.to_text())
    if args.table:
        write_table(args.table, summary.rows(), summary.splits)
    if args.plot:
        plot_table(args.plot, summary.rows(), summary.splits)
    return summary


def register_eval(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs eval`` to its parser ``p``."""
    eval_options().add(p)
    p.add_argument("--table", help="write the Markdown table here")
    p.add_argument("--plot", help="write the PNG bar chart here")
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_eval)


def ablate_options() -> ConfigOptions:
    """The fields of :class:`examples.ablation.AblationConfig` as ``rrs ablate`` options."""
    from examples.ablation import VARIANTS, AblationConfig
    from examples.demo_rig import ACTION_SPACES

    return ConfigOptions(AblationConfig, flags={
        "out": Flag(metavar="DIR"), "variants": Flag(choices=VARIANTS),
        "splits": Flag("--split", metavar="SPLIT"), "max_episodes": Flag(metavar="N"),
        "data": Flag(metavar="DIR"), "action_space": Flag(choices=ACTION_SPACES),
        "image_shift": Flag(metavar="PX"), "joint_noise": Flag(metavar="RAD"),
        "noisy_copies": Flag(metavar="K"), "cache_frames": Flag(metavar="N")})  # fmt: skip


def cmd_ablate(args: argparse.Namespace) -> Any:
    """``rrs ablate --out DIR``."""
    from examples.ablation import run_ablation

    summary = run_ablation(ablate_options().build(args))
    print(summary.to_text())
    return summary


def register_ablate(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs ablate`` to its parser ``p``."""
    ablate_options().add(p)
    add_json_option(p)
    p.set_defaults(func=cmd_ablate)


def cmd_ablate_report(args: argparse.Namespace) -> Any:
    """``rrs ablate-report DIR... --out DIR``."""
    from examples.evaluation.pooled import pool_ablations, pooled_markdown, write_pooled

    pooled = pool_ablations(args.runs)
    paths = write_pooled(pooled, args.out)
    print(pooled_markdown(pooled))
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return pooled.to_dict()


def register_ablate_report(p: argparse.ArgumentParser) -> None:
    """Add ``rrs ablate-report`` to the subcommand parsers ``sub``."""
    p.add_argument("runs", nargs="+", help="`rrs ablate --out` directories (or their eval.json)")
    add_out_option(p, help="directory for pooled.md, pooled.json and pooled.png")
    add_json_option(p)
    p.set_defaults(func=cmd_ablate_report)
