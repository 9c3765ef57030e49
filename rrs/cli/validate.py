"""``rrs validate DATASET [--replay N] [--json REPORT]``: exit code 2 when a check fails.

Registered in :data:`rrs.cli.COMMANDS`; the checks are imported inside the command. The
JSON report is written before the failure is raised, so a failing dataset still gets one.
"""

from __future__ import annotations

import argparse
from typing import Any

from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option, add_quiet_option, engine_options, write_json
from rrs.core.errors import DatasetError


class ValidationFailed(DatasetError):
    """At least one check failed (``rrs validate`` exits with code 2)."""


def validate_options() -> tuple[ConfigOptions, ...]:
    """The config fields ``rrs validate`` exposes: its own and the engine's."""
    from validators.validate import ValidateConfig

    return (
        ConfigOptions(ValidateConfig, exclude={
            "lerobot": "the Python API (lerobot loads the dataset: always checked)",
            "progress": "--quiet", "scene": "the embedded demo scene (replay)",
            "engine": "--engine, --workers, --ray-address"},
            flags={"dataset": Flag("dataset", help="dataset to check"),
                   "replay": Flag(metavar="N"), "tangent_deg": Flag(metavar="DEG")}),
        engine_options(),
    )  # fmt: skip


def cmd_validate(args: argparse.Namespace) -> Any:
    """``rrs validate``: schema, labels, label-set trajectories and physics replay."""
    from examples.replay_scene import open_scene
    from validators.validate import validate

    own, engine = validate_options()
    cfg = own.build(args, progress=not args.quiet, scene=open_scene, engine=engine.build(args))
    report = validate(cfg)
    print(report.to_text())
    doc = report.to_dict()
    if args.realism:
        doc["realism"] = _realism(args)
    if not report.ok:
        write_json(args.json, doc)
        failed = [r.name for r in report.results if not r.ok]
        raise ValidationFailed(f"{args.dataset}: {len(failed)} check(s) failed: {failed}")
    return doc


def _realism(args: argparse.Namespace) -> dict[str, Any]:
    """``--realism N``: label sets against the scripted demonstrator (a measurement)."""
    import dataclasses

    from examples.realism import realism, realism_markdown, realism_table

    samples = realism(args.dataset, args.realism, seed=args.seed)
    table = realism_table(samples)
    print(f"realism: {len(samples)} label sets against the scripted demonstrator\n"
          + realism_markdown(table))  # fmt: skip
    return {"table": table, "samples": [dataclasses.asdict(r) for r in samples]}


def register_validate(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs validate`` to its parser ``p``."""
    for options in validate_options():
        options.add(p)
    p.add_argument(
        "--realism",
        type=int,
        default=0,
        metavar="N",
        help="compare N label sets' paths with the scripted demonstrator's from the same "
        "state (Panda demo-scene datasets; default 0)",
    )
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_validate)
