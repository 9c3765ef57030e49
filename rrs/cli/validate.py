"""``rrs validate DATASET [--replay N] [--json REPORT]``: exit code 2 when a check fails.

Registered in :data:`rrs.cli.COMMANDS`; the checks are imported inside the command. The
JSON report is written before the failure is raised, so a failing dataset still gets one.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rrs.cli.options import add_engine_options, add_json_option, add_quiet_option, write_json
from rrs.errors import DatasetError


class ValidationFailed(DatasetError):
    """At least one check failed (``rrs validate`` exits with code 2)."""


def cmd_validate(args: argparse.Namespace) -> Any:
    """``rrs validate``: schema, labels, label-set trajectories and physics replay."""
    from dataset_tools.engine import Engine
    from examples.replay_scene import open_scene
    from validators.validate import ValidateConfig, validate

    cfg = ValidateConfig(
        dataset=Path(args.dataset),
        replay=args.replay,
        seed=args.seed,
        min_replay_success=args.min_replay_success,
        tangent_deg=args.tangent_deg,
        progress=not args.quiet,
        scene=open_scene,
        engine=Engine(kind=args.engine, workers=args.workers, ray_address=args.ray_address),
    )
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


def register_validate(sub: Any) -> None:
    """Add ``rrs validate`` to the subcommand parsers ``sub``."""
    p = sub.add_parser(
        "validate", help="check a RAIN dataset (schema, labels, trajectories, physics replay)"
    )
    p.add_argument("dataset", help="dataset to check")
    p.add_argument(
        "--replay",
        type=int,
        default=0,
        metavar="N",
        help="replay N label sets in MuJoCo (demo-scene datasets; default 0)",
    )
    p.add_argument(
        "--realism",
        type=int,
        default=0,
        metavar="N",
        help="compare N label sets' paths with the scripted demonstrator's from the same "
        "state (Panda demo-scene datasets; default 0)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the replay and realism samples")
    p.add_argument(
        "--min-replay-success",
        type=float,
        default=0.8,
        help="replay success rate below which validation fails (default 0.8)",
    )
    p.add_argument(
        "--tangent-deg",
        type=float,
        default=None,
        help="largest junction tangent angle of a Hermite approach (default: what augment used)",
    )
    p.add_argument("--workers", type=int, default=1, help="replay processes (default 1)")
    add_engine_options(p)
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_validate)
