"""``rrs train DATASET --preset ... --out DIR`` and ``python -m rrs.cli.train``.

Multi-GPU: ``torchrun --nproc_per_node 4 -m rrs.cli.train DATASET --preset rain-s --out DIR``.
``--output-dir`` is kept as an alias of ``--out``.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from typing import Any

from rain_model.presets import PRESET_NAMES
from rain_model.request import TrainRequest, train
from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option, write_json


def train_options() -> ConfigOptions:
    """The fields of :class:`rain_model.request.TrainRequest` as ``rrs train`` options; a
    training field left out keeps the preset's value."""
    return ConfigOptions(TrainRequest, flags={
        "dataset": Flag("dataset", help="root of a labelled LeRobot v3 dataset"),
        "output_dir": Flag("--out", metavar="DIR", aliases=("--output-dir",),
                           help="run directory (checkpoints, loss log)"),
        "preset": Flag(choices=PRESET_NAMES), "encoder_path": Flag(metavar="DIR"),
        "clip_path": Flag(metavar="DIR"), "image_shift": Flag(metavar="PX"),
        "cache_frames": Flag(metavar="N"), "device": Flag(choices=("cpu", "cuda"))})  # fmt: skip


def add_train_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``train`` options to ``parser``."""
    train_options().add(parser)
    add_json_option(parser)


def request_from_args(ns: argparse.Namespace) -> TrainRequest:
    """The :class:`rain_model.request.TrainRequest` of parsed ``train`` options."""
    request: TrainRequest = train_options().build(ns)
    return request


def cmd_train(ns: argparse.Namespace) -> dict[str, Any] | None:
    """``rrs train``: fit, print a summary and return it (``None`` on ranks other than 0)."""
    request = request_from_args(ns)
    result = train(request)
    if int(os.environ.get("RANK", "0")) != 0:  # under torchrun, rank 0 reports
        return None
    print(
        f"rain_model.fit: {result.steps} steps, finished={result.finished}, "
        f"output {result.output_dir}"
    )
    for stage, losses in result.last_losses.items():
        print(f"  {stage}: " + ", ".join(f"{k} {v:.4g}" for k, v in sorted(losses.items())))
    return {
        "output_dir": str(result.output_dir),
        "preset": request.preset,
        "steps": result.steps,
        "finished": result.finished,
        "resumed_from": result.resumed_from,
        "last_losses": result.last_losses,
    }


def register_train(parser: argparse.ArgumentParser) -> None:
    """Add ``rrs train`` to the ``rrs`` subcommand parsers ``sub``."""
    add_train_arguments(parser)
    parser.set_defaults(func=cmd_train)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m rrs.cli.train DATASET --preset ... --out ...`` (what ``torchrun`` runs)."""
    parser = argparse.ArgumentParser(prog="python -m rrs.cli.train", description=__doc__)
    add_train_arguments(parser)
    args = parser.parse_args(argv)
    write_json(args.json, cmd_train(args))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
