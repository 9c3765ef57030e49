"""The ``rrs`` command line (application layer): thin wrappers that build a config and call
a library function.

One module per command group (``rrs.cli.demo_data``, ``.train``, ``.annotate``, ``.augment``,
``.validate``, ``.evaluate``, ``.datasets``) adds its subcommands' options (:data:`COMMANDS`);
options that set a config field are built from the config dataclass
(:mod:`rrs.cli.config_options`), the shared ones (``--json``, ``--out``, ``--overwrite``,
``--quiet``) come from :mod:`rrs.cli.options`.
Every subcommand prints a one-screen summary and, with ``--json PATH``, writes it as JSON.
Exit codes, one table for every command, are :mod:`rrs.cli.exit_codes`'; no command prints
a traceback.
Every output path (``--out``, ``--json``, ...) is checked against every input path of the
command before it runs (:func:`rrs.cli.paths.check_command_paths`).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rrs.cli.exit_codes import run_command
from rrs.cli.options import write_json
from rrs.cli.paths import check_command_paths


@dataclass(frozen=True)
class Command:
    """One subcommand: its name, its ``--help`` line and where its options are added.

    ``register`` is ``"module:function"``; the function takes the subcommand's parser. It
    is imported only when the command runs (or for a full parser), so ``rrs info`` does not
    pay for the imports of ``rrs eval``'s options.
    """

    name: str
    register: str
    help: str

    def add_options(self, parser: argparse.ArgumentParser) -> None:
        """Import the registrar and let it add the command's options to ``parser``."""
        module, func = self.register.split(":")
        getattr(importlib.import_module(module), func)(parser)


#: Every subcommand, in ``rrs --help`` order.
COMMANDS: tuple[Command, ...] = (  # fmt: skip
    Command("demo-data", "rrs.cli.demo_data:register_demo_data",
            "generate the embedded MuJoCo demonstration dataset"),
    Command("train", "rrs.cli.train:register_train",
            "train a RAIN policy on a labelled dataset"),
    Command("annotate", "rrs.cli.annotate:register_annotate",
            "add RAIN labels (subtasks, masks, progress, plans, chunks) to a LeRobot dataset"),
    Command("propose-boxes", "rrs.cli.annotate:register_propose_boxes",
            "propose the seed boxes of the registry's objects with a detector (OWLv2)"),
    Command("inspect", "rrs.cli.annotate:register_inspect",
            "draw an annotated episode: masks, plans, timeline"),
    Command("view", "rrs.cli.view:register_view",
            "write one episode as a rerun recording (.rrd)"),
    Command("augment", "rrs.cli.augment:register_augment",
            "synthesise RRS retarget label sets for every frame"),
    Command("inspect-rrs", "rrs.cli.augment:register_inspect_rrs",
            "draw a few retarget label sets of an augmented dataset (approach, junction, "
            "reference, retarget mask)"),
    Command("validate", "rrs.cli.validate:register_validate",
            "check a RAIN dataset (schema, labels, trajectories, physics replay)"),
    Command("eval", "rrs.cli.evaluate:register_eval",
            "closed-loop success of RAIN checkpoints on the MuJoCo splits"),
    Command("ablate", "rrs.cli.evaluate:register_ablate",
            "no retarget vs linear vs RRS: train rain-tiny, evaluate"),
    Command("ablate-report", "rrs.cli.evaluate:register_ablate_report",
            "pool `rrs ablate` work directories (one per seed): success mean ± standard error"),
    Command("dashboard", "rrs.cli.dashboard:register_dashboard",
            "a local web app: run a policy on a live robot (click-to-act), label seed boxes"),
    Command("run", "rrs.cli.dashboard:register_run",
            "the dashboard's Act loop headless: a checkpoint on a robot (--robot sim)"),
    Command("import-mcap", "rrs.cli.datasets:register_import_mcap",
            "import ROS 2 MCAP recordings as a LeRobot dataset"),
    Command("convert-v21", "rrs.cli.datasets:register_convert_v21",
            "convert a LeRobot v2.1 dataset into a new v3.0 dataset (lerobot's converter)"),
    Command("info", "rrs.cli.datasets:register_info",
            "summarise a LeRobot / RAIN dataset"),
    Command("merge", "rrs.cli.datasets:register_merge",
            "merge datasets, keeping meta/rain consistent"),
    Command("split", "rrs.cli.datasets:register_split",
            "split a dataset by episodes, keeping meta/rain"),
    Command("delete-episodes", "rrs.cli.datasets:register_delete_episodes",
            "copy a dataset without some episodes"),
    Command("reattach", "rrs.cli.datasets:register_reattach",
            "give meta/rain back to a dataset lerobot's own edit tools wrote (a copy at --out)"),
)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``rrs``: every command's options, or only ``command``'s (the
    others then have their ``--help`` line and no options)."""
    parser = argparse.ArgumentParser(
        prog="rrs",
        description="RAIN data engine: generate, import, annotate, retarget (RRS), validate "
        "and train on LeRobot datasets.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for c in COMMANDS:
        p = sub.add_parser(c.name, help=c.help)
        if command is None or command == c.name:
            c.add_options(p)
    return parser


def _command_of(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names (its first word), if it is one of :data:`COMMANDS`."""
    first = next((a for a in argv if not a.startswith("-")), None)
    return first if any(c.name == first for c in COMMANDS) else None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rrs`` console script."""
    os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on CPU-only machines
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(_command_of(argv)).parse_args(argv)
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
