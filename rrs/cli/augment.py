"""``rrs augment`` and ``rrs inspect-rrs``: build an :class:`AugmentConfig`, run the stages.

``rrs augment`` composes the two stages of the application: an unlabelled SRC is first
annotated (:func:`annotators.annotate.annotate`, the code behind ``rrs annotate``, with
the ``--registry`` given, else from SRC's recorded subtask table when it names every target,
:func:`annotators.annotate.recorded_table`, as ``rrs annotate`` does) into a temporary
sibling of DST that is removed afterwards, and that copy is augmented
(:func:`annotate_then_augment`). Registered in :data:`rrs.cli.COMMANDS`; the stages are
imported inside the functions.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rrs.augment import AugmentConfig, AugmentSummary

from rrs.cli.config_options import ConfigOptions, Flag
from rrs.cli.options import add_json_option, add_out_option, add_quiet_option
from rrs.cli.robot_options import add_robot_options, robot_from_args


def augment_options() -> ConfigOptions:
    """``AugmentConfig``'s fields as options (imported when ``rrs augment`` runs)."""
    from dataset_tools.engine import ENGINES
    from rrs.augment import AugmentConfig
    from rrs.core.retarget_types import RETARGET_PRESETS
    from rrs.core.timing import SOLVERS

    return ConfigOptions(
        AugmentConfig,
        exclude={"shard": "--shard I/N", "limits": "--speed and --acceleration",
                 "workspace": "the Python API (default: the demos' EE box + margin)",
                 "rules": "the Python API (the paper's hand-state table)",
                 "progress": "--quiet"},
        flags={"src": Flag("src", help="source dataset (labelled by rrs annotate, or "
                                       "annotated first)"),
               "out": Flag(metavar="DIR"), "method": Flag(choices=tuple(RETARGET_PRESETS)),
               "max_candidates": Flag(metavar="K"), "engine": Flag(choices=ENGINES),
               "ray_address": Flag(metavar="ADDR"), "d_max": Flag(metavar="M"),
               "percentile": Flag(metavar="P"), "workspace_margin": Flag(metavar="M"),
               "tangent_deg": Flag(metavar="DEG"), "timing_solver": Flag(choices=SOLVERS)},
    )  # fmt: skip


def cmd_augment(args: argparse.Namespace) -> Any:
    """``rrs augment``: add K retarget label sets per frame to a labelled dataset."""
    from rrs.augment import ShardSpec
    from rrs.core.errors import ConfigError
    from rrs.core.timing import CartesianLimits

    if (args.speed is None) != (args.acceleration is None):
        raise ConfigError("--speed and --acceleration go together (explicit limits)")
    if args.merge and args.shard:
        raise ConfigError("--merge joins shards into DST; it does not take --shard")
    limits = None if args.speed is None else CartesianLimits(args.speed, args.acceleration)
    cfg = augment_options().build(
        args, shard=ShardSpec.parse(args.shard) if args.shard else None, limits=limits,
        progress=not args.quiet,
    )  # fmt: skip
    merge = [Path(m) for m in args.merge] if args.merge else None
    summary = annotate_then_augment(
        cfg,
        registry=args.registry,
        merge=merge,
        boxes=args.boxes,
        cameras=args.cameras,
        robot=robot_from_args(args),
        action_space=args.action_space,
        observe_gripper_range=args.gripper_open is None and args.gripper_closed is None,
    )
    print(summary.to_text())
    return summary


def annotate_then_augment(
    cfg: AugmentConfig,
    *,
    registry: str | None = None,
    merge: list[Path] | None = None,
    boxes: str | None = None,
    cameras: str | None = None,
    robot: Any = None,
    action_space: str | None = None,
    observe_gripper_range: bool = True,
) -> AugmentSummary:
    """:func:`rrs.augment.augment` on ``cfg.src``, annotated first when it has no labels.

    Args:
        cfg: The augment options; its ``src`` may be unlabelled.
        registry: Task registry for annotating an unlabelled source (``rrs annotate
            --registry``).
        boxes: Mask seed boxes for annotating an unlabelled source (``--boxes``).
        cameras: Camera calibration file for annotating (``--cameras``: hand cameras are
            masked from 3-D).
        robot: :class:`rrs.core.robots.RobotSpec` for annotating (``None``: the dataset's).
        action_space: ``ee_delta`` / ``joint_absolute`` for annotating (``None``: detected).
        observe_gripper_range: Read the gripper range from the follower when annotating
            (False: the robot's, as ``--gripper-open``/``--gripper-closed`` give it).
        merge: Shard directories to join instead of computing (see ``augment``).

    Returns:
        The augment summary, with ``annotated`` set and the annotate time included.

    Raises:
        ConfigError: An unlabelled source with ``--shard`` (every shard must read the
            same labels: annotate once first).
    """
    from dataset_tools.lerobot_io import check_output_path
    from dataset_tools.output_paths import temp_sibling
    from rrs.augment import augment
    from rrs.augment.inputs import has_labels
    from rrs.core.errors import ConfigError

    src = Path(cfg.src)
    if not src.is_dir():
        return augment(cfg, merge=merge)  # which says what is wrong with SRC
    files = [Path(f) for f in (registry, boxes, cameras) if f and Path(f).exists()]
    out = check_output_path(cfg.destination(), overwrite=cfg.overwrite, inputs=[src, *files])
    if has_labels(src):
        return augment(cfg, merge=merge)
    if cfg.shard is not None and merge is None:
        raise ConfigError(
            f"{cfg.src} has no labels: annotate it once with rrs annotate before "
            "sharding, so every shard reads the same labels"
        )
    from annotators.annotate import AnnotateConfig, annotate, subtask_source
    from dataset_tools.rain_meta import RainMeta, has_rain_meta, read_rain_meta

    tmp = temp_sibling(out, "annotate")  # removed by the next run if this one is killed
    acfg = AnnotateConfig(src=src, out=tmp, registry=registry, boxes=boxes, cameras=cameras,
                          robot=robot,
                          action_space=action_space, overwrite=True, progress=cfg.progress,
                          observe_gripper_range=observe_gripper_range)  # fmt: skip
    recorded = read_rain_meta(src) if has_rain_meta(src) else RainMeta()
    use_table = subtask_source(acfg, recorded) == "meta"  # what `rrs annotate` decides
    t0 = time.perf_counter()
    try:
        annotate(acfg)
        seconds = time.perf_counter() - t0
        summary = augment(dataclasses.replace(cfg, src=tmp, out=out, shard=None), merge=merge)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    summary.src = str(cfg.src)
    summary.annotated = True
    summary.annotated_from = (
        "meta/rain/subtasks.json"
        if use_table
        else (f"registry {registry}" if registry else "gripper events alone")
    )
    summary.seconds["annotate"] = seconds
    summary.seconds["total"] = summary.seconds.get("total", 0.0) + seconds
    return summary


def register_augment(p: argparse.ArgumentParser) -> None:
    """Add the options of ``rrs augment`` to its parser ``p``."""
    augment_options().add(p)
    p.add_argument("--shard", metavar="I/N",
                   help="process episode range I of N (0-based) into a shard directory")
    p.add_argument("--merge", nargs="+", metavar="SHARD",
                   help="join shard directories of SRC into the output dataset")
    p.add_argument("--speed", type=float, help="explicit EE speed limit, m/s")
    p.add_argument("--acceleration", type=float, help="explicit EE acceleration limit, m/s^2")
    p.add_argument("--registry", help="task registry for annotating an unlabelled SRC")
    p.add_argument("--boxes", help="mask seed boxes for annotating an unlabelled SRC")
    p.add_argument("--cameras", metavar="FILE",
                   help="camera calibration for annotating an unlabelled SRC (hand cameras "
                        "are then masked from 3-D)")  # fmt: skip
    add_robot_options(p)
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_augment)


def cmd_inspect_rrs(args: argparse.Namespace) -> Any:
    """``rrs inspect-rrs``: images of a few retarget label sets."""
    from rrs.augment.inspect_sets import inspect_label_sets

    summary = inspect_label_sets(
        Path(args.dataset), Path(args.out), count=args.count, seed=args.seed, scale=args.scale
    )
    print(summary.to_text())
    return summary


def register_inspect_rrs(p: argparse.ArgumentParser) -> None:
    """Add ``rrs inspect-rrs`` to the subcommand parsers ``sub``."""
    p.add_argument("dataset", help="augmented dataset")
    add_out_option(p, help="output directory for the PNG files")
    p.add_argument("--count", type=int, default=3, help="label sets to draw (default 3)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sample")
    p.add_argument("--scale", type=int, default=4, help="image upscaling factor (default 4)")
    add_json_option(p)
    p.set_defaults(func=cmd_inspect_rrs)
