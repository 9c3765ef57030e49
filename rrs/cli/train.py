"""Entry point of ``rrs train DATASET --preset ...`` and of ``python -m rain_model.cli``.

``rrs/cli.py`` wires it as::

    from rain_model.cli import add_train_arguments, request_from_args, train
    add_train_arguments(subparsers.add_parser("train"))
    result = train(request_from_args(namespace))

Multi-GPU: ``torchrun --nproc_per_node 4 -m rain_model.cli DATASET --preset rain-s ...``.
"""

from __future__ import annotations

import argparse
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from rain_model.configuration_rain import RainConfig
from rain_model.presets import PRESET_NAMES, get_preset


@dataclass(frozen=True)
class TrainRequest:
    """Everything ``rrs train`` passes to the trainer; unset fields keep the preset's value.

    Attributes:
        dataset: Root of the labelled LeRobot dataset.
        output_dir: Run directory.
        preset: ``rain-s``, ``rain-l`` or ``rain-tiny``.
        encoder_path: Local DINOv2 directory (required by ``rain-s``/``rain-l`` unless
            ``random_encoder``).
        clip_path: Local CLIP text directory; switches the action-type embedding to CLIP.
        random_encoder: Use a random-initialised encoder of the preset's size.
        stage1_steps, stage2_steps, groups_per_batch, frames_per_group, lr, rrs_probability,
            num_workers, seed: Overrides of the training section.
        device: ``cpu``, ``cuda`` or ``None`` (CUDA when available).
        resume: Continue the run in ``output_dir``.
        overwrite: Replace a non-empty ``output_dir``.
        json_path: Also write the summary there.
    """

    dataset: str
    output_dir: str
    preset: str = "rain-s"
    encoder_path: str | None = None
    clip_path: str | None = None
    random_encoder: bool = False
    stage1_steps: int | None = None
    stage2_steps: int | None = None
    groups_per_batch: int | None = None
    frames_per_group: int | None = None
    lr: float | None = None
    rrs_probability: float | None = None
    num_workers: int | None = None
    seed: int | None = None
    device: str | None = None
    resume: bool = False
    overwrite: bool = False
    json_path: str | None = None

    def to_config(self) -> RainConfig:
        """The preset with this request's overrides applied (validated)."""
        cfg = get_preset(self.preset)
        names = (
            "stage1_steps",
            "stage2_steps",
            "groups_per_batch",
            "frames_per_group",
            "lr",
            "rrs_probability",
            "num_workers",
            "seed",
        )
        train = {k: getattr(self, k) for k in names if getattr(self, k) is not None}
        enc: dict[str, Any] = {}
        if self.encoder_path is not None:
            enc["path"] = self.encoder_path
        if self.random_encoder:
            enc["pretrained"] = False
        model: dict[str, Any] = {}
        if enc:
            model["encoder"] = replace(cfg.model.encoder, **enc)
        if self.clip_path is not None:
            model |= {"clip_path": self.clip_path, "action_embedding": "clip"}
        return cfg.replace(train=train, model=model)


def train(request: TrainRequest) -> Any:
    """Run :func:`rain_model.fit` for ``request``, print a summary and return the FitResult."""
    from rain_model.trainer import fit

    result = fit(
        request.dataset,
        request.to_config(),
        output_dir=request.output_dir,
        resume=request.resume,
        overwrite=request.overwrite,
        device=request.device,
    )
    if int(os.environ.get("RANK", "0")) != 0:  # under torchrun, rank 0 reports
        return result
    summary = {
        "output_dir": str(result.output_dir),
        "preset": request.preset,
        "steps": result.steps,
        "finished": result.finished,
        "resumed_from": result.resumed_from,
        "last_losses": result.last_losses,
    }
    print(
        f"rain_model.fit: {result.steps} steps, finished={result.finished}, "
        f"output {result.output_dir}"
    )
    for stage, losses in result.last_losses.items():
        print(f"  {stage}: " + ", ".join(f"{k} {v:.4g}" for k, v in sorted(losses.items())))
    if request.json_path:
        Path(request.json_path).write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return result


def add_train_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``train`` options to ``parser``."""
    parser.add_argument("dataset", help="root of a labelled LeRobot v3 dataset")
    parser.add_argument("--preset", default="rain-s", choices=PRESET_NAMES)
    parser.add_argument("--output-dir", required=True)
    parser.add_argument("--encoder-path", help="local DINOv2 directory (save_pretrained layout)")
    parser.add_argument("--clip-path", help="local CLIP text directory (model + tokenizer)")
    parser.add_argument(
        "--random-encoder",
        action="store_true",
        help="random-initialised encoder of the preset's size",
    )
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
    parser.add_argument("--device", choices=("cpu", "cuda"))
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--overwrite", action="store_true")
    parser.add_argument("--json", dest="json_path", help="also write the summary as JSON")


def request_from_args(ns: argparse.Namespace) -> TrainRequest:
    """The :class:`TrainRequest` of parsed ``train`` options."""
    fields = TrainRequest.__dataclass_fields__
    return TrainRequest(**{k: v for k, v in vars(ns).items() if k in fields})


def _run_train(ns: argparse.Namespace) -> Any:
    return train(request_from_args(ns))


def register_train(sub: Any) -> None:
    """Add ``rrs train`` to the ``rrs`` subcommand parsers ``sub``."""
    parser = sub.add_parser("train", help="train a RAIN policy on a labelled dataset")
    add_train_arguments(parser)
    parser.set_defaults(func=_run_train)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m rain_model.cli DATASET --preset ... --output-dir ...``."""
    parser = argparse.ArgumentParser(prog="python -m rain_model.cli", description=__doc__)
    add_train_arguments(parser)
    train(request_from_args(parser.parse_args(argv)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
