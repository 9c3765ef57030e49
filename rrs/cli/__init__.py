"""The ``rrs`` command line: thin wrappers that build a config and call a library function.

Every subcommand prints a one-screen summary and, with ``--json PATH``, writes it as JSON.
Errors the toolkit raises on purpose (:class:`rrs.errors.RainError`) end the command with
exit code 2 and their message; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from rrs.errors import EmptyOutputError, RainError


def _write_json(path: str | None, summary: Any) -> None:
    if path is None:
        return
    is_instance = dataclasses.is_dataclass(summary) and not isinstance(summary, type)
    data = dataclasses.asdict(summary) if is_instance else summary
    Path(path).write_text(json.dumps(data, indent=2, sort_keys=True, default=str) + "\n")


def cmd_demo_data(args: argparse.Namespace) -> Any:
    """``rrs demo-data``: scripted MuJoCo demonstrations -> LeRobot v3 dataset."""
    from examples.demo_data import DemoDataConfig, generate

    cfg = DemoDataConfig(
        out=Path(args.out), episodes=args.episodes, seed=args.seed, resolution=args.resolution,
        families=tuple(args.families) if args.families else DemoDataConfig.families,
        overwrite=args.overwrite, progress=not args.quiet,
    )  # fmt: skip
    summary = generate(cfg)
    print(summary.to_text())
    return summary


def register_demo_data(sub: Any) -> None:
    """Add ``rrs demo-data`` to the subcommand parsers ``sub``."""
    demo = sub.add_parser("demo-data", help="generate the embedded MuJoCo demonstration dataset")
    demo.add_argument("--out", required=True, help="output dataset directory (must not exist)")
    demo.add_argument("--episodes", type=int, default=10, help="successful episodes to write")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--resolution", type=int, default=128, help="square image size, pixels")
    demo.add_argument("--families", nargs="+", default=None,
                      help="task families (default: all: place_one place_two drawer_store)")
    demo.add_argument("--overwrite", action="store_true", help="replace an existing --out")
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    add_json_option(demo)
    demo.set_defaults(func=cmd_demo_data)


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """The ``--json PATH`` option every subcommand has."""
    parser.add_argument("--json", metavar="PATH", help="also write the summary as JSON")


#: Subcommand registrars, in ``rrs --help`` order. Each is ``"module:function"`` taking the
#: subparsers object; modules are imported only to register, so keep their imports light
#: (import heavy dependencies inside the command function).
COMMANDS: tuple[str, ...] = (
    "rrs.cli:register_demo_data",
    "rrs.cli.train:register_train",
    "rrs.cli.annotate:register_annotate",
    "rrs.cli.annotate:register_inspect",
    "rrs.cli.augment:register_augment",
    "rrs.cli.augment:register_inspect_rrs",
    "rrs.cli.validate:register_validate",
    "rrs.cli.evaluate:register_eval",
    "rrs.cli.evaluate:register_ablate",
    "rrs.cli.datasets:register_import_mcap",
    "rrs.cli.datasets:register_info",
    "rrs.cli.datasets:register_merge",
    "rrs.cli.datasets:register_split",
    "rrs.cli.datasets:register_delete_episodes",
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rrs`` (exposed for tests and documentation)."""
    parser = argparse.ArgumentParser(
        prog="rrs",
        description="RAIN data engine: generate, import, annotate, retarget (RRS), validate "
        "and train on LeRobot datasets.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for entry in COMMANDS:
        module, func = entry.split(":")
        getattr(importlib.import_module(module), func)(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rrs`` console script."""
    os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on CPU-only machines
    args = build_parser().parse_args(argv)
    func: Callable[[argparse.Namespace], Any] = args.func
    try:
        summary = func(args)
    except EmptyOutputError as exc:
        print(f"rrs {args.command}: nothing written: {exc}", file=sys.stderr)
        return 3
    except RainError as exc:
        print(f"rrs {args.command}: error: {exc}", file=sys.stderr)
        return 2
    _write_json(getattr(args, "json", None), summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
