"""The ``rrs`` command line (application layer): thin wrappers that build a config and call
a library function.

One module per command group (``rrs.cli.demo_data``, ``.train``, ``.annotate``, ``.augment``,
``.validate``, ``.evaluate``, ``.datasets``) registers its subcommands; the shared options
(``--json``, ``--out``, ``--overwrite``, ``--quiet``) come from :mod:`rrs.cli.options`.
Every subcommand prints a one-screen summary and, with ``--json PATH``, writes it as JSON.
Exit codes, one table for every command, are :mod:`rrs.cli.exit_codes`' (0 ok, 1 bug,
2 bad input, 3 nothing produced, 130 SIGINT, 143 SIGTERM); no command prints a traceback.
Every output path (``--out``, ``--json``, ...) is checked against every input path of the
command before it runs (:func:`rrs.cli.paths.check_command_paths`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from rrs.cli.exit_codes import run_command
from rrs.cli.options import write_json
from rrs.cli.paths import check_command_paths

#: Subcommand registrars, in ``rrs --help`` order. Each is ``"module:function"`` taking the
#: subparsers object; modules are imported only to register, so keep their imports light
#: (import heavy dependencies inside the command function).
COMMANDS: tuple[str, ...] = (
    "rrs.cli.demo_data:register_demo_data",
    "rrs.cli.train:register_train",
    "rrs.cli.annotate:register_annotate",
    "rrs.cli.annotate:register_inspect",
    "rrs.cli.view:register_view",
    "rrs.cli.augment:register_augment",
    "rrs.cli.augment:register_inspect_rrs",
    "rrs.cli.validate:register_validate",
    "rrs.cli.evaluate:register_eval",
    "rrs.cli.evaluate:register_ablate",
    "rrs.cli.evaluate:register_ablate_report",
    "rrs.cli.datasets:register_import_mcap",
    "rrs.cli.datasets:register_info",
    "rrs.cli.datasets:register_merge",
    "rrs.cli.datasets:register_split",
    "rrs.cli.datasets:register_delete_episodes",
    "rrs.cli.datasets:register_reattach",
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

    def call() -> Any:
        check_command_paths(args)
        summary = func(args)
        write_json(getattr(args, "json", None), summary)
        return summary

    code, _ = run_command(args.command, call)
    return code


if __name__ == "__main__":
    sys.exit(main())
