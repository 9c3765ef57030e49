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
from rrs.cli.options import (
    add_json_option,
    add_out_option,
    add_overwrite_option,
    add_quiet_option,
    write_json,
)


def add_train_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``train`` options to ``parser``."""
    parser.add_argument("dataset", help="root of a labelled LeRobot v3 dataset")
    parser.add_argument("--preset", default="rain-s", choices=PRESET_NAMES)
    add_out_option(parser, help="run directory (checkpoints, loss log)",
                   aliases=("--output-dir",), dest="output_dir")  # fmt: skip
    parser.add_argument("--encoder-path", help="local DINOv2 directory (save_pretrained layout)")
    parser.add_argument("--clip-path", help="local CLIP text directory (model + tokenizer)")
    parser.add_argument(
        "--random-encoder",
        action="store_true",
        help="random-initialised encoder of the preset's size",
    )
    parser.add_argument("--target-geometry", action=argparse.BooleanOptionalAction,
                        default=None, help="tokens of each view's target-mask centroid, extent "
                        "and feature keypoints beside TCE (--no-target-geometry: the paper's "
                        "TCE alone; default: the preset's)")  # fmt: skip
    parser.add_argument("--privileged-target", action="store_true",
                        help="give the model the true interaction point as an input (the "
                        "diagnostic ladder's upper bound; evaluation reads it from the "
                        "simulator; not a deployable policy)")  # fmt: skip
    for name, typ in (
        ("stage1-steps", int),
        ("stage2-steps", int),
        ("groups-per-batch", int),
        ("frames-per-group", int),
        ("lr", float),
        ("rrs-probability", float),
        ("num-workers", int),
        ("seed", int),
    ):
        parser.add_argument(f"--{name}", type=typ)
    parser.add_argument("--image-shift", type=int, metavar="PX",
                        help="shift each view and its mask by up to PX pixels of the encoder's "
                        "input during training (DrQ's random shift; default 0)")  # fmt: skip
    parser.add_argument("--cache-frames", type=int, metavar="N",
                        help="decoded frames each data process keeps in memory (rain-tiny: "
                        "16384; give at least the dataset's frames, or every batch decodes "
                        "video again)")  # fmt: skip
    parser.add_argument("--device", choices=("cpu", "cuda"))
    parser.add_argument("--resume", action="store_true")
    add_overwrite_option(parser)
    add_quiet_option(parser)
    add_json_option(parser)


def request_from_args(ns: argparse.Namespace) -> TrainRequest:
    """The :class:`rain_model.request.TrainRequest` of parsed ``train`` options."""
    fields = TrainRequest.__dataclass_fields__
    return TrainRequest(**{k: v for k, v in vars(ns).items() if k in fields})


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


def register_train(sub: Any) -> None:
    """Add ``rrs train`` to the ``rrs`` subcommand parsers ``sub``."""
    parser = sub.add_parser("train", help="train a RAIN policy on a labelled dataset")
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
