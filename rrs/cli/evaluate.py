"""``rrs eval``, ``rrs ablate``, ``rrs ablate-report``: argument parsing only (light imports)."""

from __future__ import annotations

import argparse
from typing import Any

from rrs.cli.options import add_json_option, add_out_option, add_quiet_option


def cmd_eval(args: argparse.Namespace) -> Any:
    """``rrs eval CHECKPOINT... --split NAME...``."""
    from examples.evaluation.evaluate import EvalRequest, evaluate
    from examples.evaluation.table import plot_table, write_table

    req = EvalRequest(checkpoints=tuple(args.checkpoints), splits=tuple(args.split),
                      variants=tuple(args.variants or ()), render_size=args.render_size,
                      max_episodes=args.max_episodes, open_loop=args.open_loop,
                      stride=args.stride, device=args.device, threads=args.threads or None,
                      progress=not args.quiet, probe=args.probe,
                      closed_loop=not args.no_closed_loop, oracle=args.oracle,
                      oracle_action_space=args.oracle_action_space,
                      repeats=args.repeats, switching=args.switching,
                      completion_filter=args.completion_filter)  # fmt: skip
    summary = evaluate(req)
    print(summary.to_text())
    if args.table:
        write_table(args.table, summary.rows(), summary.splits)
    if args.plot:
        plot_table(args.plot, summary.rows(), summary.splits)
    return summary


def register_eval(sub: Any) -> None:
    """Add ``rrs eval`` to the subcommand parsers ``sub``."""
    from examples.demo_rig import ACTION_SPACES
    from rain_model.completion_filter import COMPLETION_FILTERS

    p = sub.add_parser("eval", help="closed-loop success of RAIN checkpoints on the MuJoCo splits")
    p.add_argument(
        "checkpoints",
        nargs="*",
        metavar="CHECKPOINT",
        help="trained RAIN directories (rrs train --out)",
    )
    p.add_argument("--oracle", action="store_true",
                   help="add an 'oracle' row: ground-truth chunks and completion labels "
                   "through the same runner (the harness check)")  # fmt: skip
    p.add_argument("--oracle-action-space", choices=ACTION_SPACES, default="ee_delta",
                   help="the oracle's actions: EE deltas (default) or joint-absolute targets, "
                   "each through its controller")  # fmt: skip
    p.add_argument("--switching", action="store_true",
                   help="also the Progress Head's switch precision and recall on the "
                   "demonstrations, for every completion filter")  # fmt: skip
    p.add_argument("--completion-filter", choices=COMPLETION_FILTERS,
                   help="what the rollouts' switching rule reads (default: the checkpoint's "
                   "deploy.completion_filter, 'none')")  # fmt: skip
    p.add_argument("--probe", action="store_true",
                   help="also the retarget probe: condition on another valid target, measure "
                   "the plan's end against its interaction point")  # fmt: skip
    p.add_argument(
        "--no-closed-loop",
        action="store_true",
        help="skip the rollouts (open-loop / probe figures only)",
    )
    p.add_argument(
        "--split",
        nargs="+",
        default=["all"],
        help="id, object, layout, task, all, a split JSON file, or a demo dataset "
        "directory (its own training episodes) (default: all)",
    )
    p.add_argument("--variants", nargs="+", help="row label per checkpoint (default: dir names)")
    p.add_argument("--render-size", type=int, default=64, help="image size, pixels")
    p.add_argument("--max-episodes", type=int, help="only the first N episodes of each split")
    p.add_argument("--repeats", type=int, default=1,
                   help="closed-loop rollouts per episode, each with its own flow-noise seed")
    p.add_argument(
        "--open-loop",
        action="store_true",
        help="also plan-endpoint and action-chunk errors on demonstrated episodes",
    )
    p.add_argument("--stride", type=int, default=8, help="frame stride of open-loop samples")
    p.add_argument("--device", default="cpu")
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads (0: torch's default)")
    p.add_argument("--table", help="write the Markdown table here")
    p.add_argument("--plot", help="write the PNG bar chart here")
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_eval)


def cmd_ablate(args: argparse.Namespace) -> Any:
    """``rrs ablate --out DIR``."""
    from examples.ablation import AblationConfig, run_ablation

    cfg = AblationConfig(out=args.out, episodes=args.episodes, resolution=args.resolution,
                         seed=args.seed, stage1_steps=args.stage1_steps,
                         stage2_steps=args.stage2_steps, variants=tuple(args.variants),
                         splits=tuple(args.split), max_episodes=args.max_episodes,
                         open_loop=not args.no_open_loop, resume=args.resume,
                         probe=not args.no_probe, closed_loop=not args.no_closed_loop,
                         data=args.data, groups_per_batch=args.groups_per_batch,
                         action_space=args.action_space, image_shift=args.image_shift,
                         joint_noise=args.joint_noise, noisy_copies=args.noisy_copies,
                         cache_frames=args.cache_frames)  # fmt: skip
    summary = run_ablation(cfg)
    print(summary.to_text())
    return summary


def register_ablate(sub: Any) -> None:
    """Add ``rrs ablate`` to the subcommand parsers ``sub``."""
    from examples.ablation import VARIANTS
    from examples.demo_rig import ACTION_SPACES

    p = sub.add_parser("ablate", help="no retarget vs linear vs RRS: train rain-tiny, evaluate")
    add_out_option(p, help="work directory (datasets, runs, table)")
    p.add_argument("--episodes", type=int, default=15, help="demo episodes")
    p.add_argument("--resolution", type=int, default=64, help="demo image size, pixels")
    p.add_argument("--seed", type=int, default=0, help="demo, augment and training seed")
    p.add_argument("--stage1-steps", type=int, default=300)
    p.add_argument("--stage2-steps", type=int, default=100)
    p.add_argument(
        "--groups-per-batch",
        type=int,
        help="subtask groups of 4 frames per batch (default 2, the preset's)",
    )
    p.add_argument("--action-space", choices=ACTION_SPACES, default="ee_delta",
                   help="the demonstrations' actions: EE deltas (default, LIBERO's) or "
                   "joint-absolute targets (rrs demo-data --action-space)")  # fmt: skip
    p.add_argument("--image-shift", type=int, default=0, metavar="PX",
                   help="random shift of the training images, pixels (rrs train --image-shift)")
    p.add_argument("--joint-noise", type=float, default=0.0, metavar="RAD",
                   help="DART perturbation of the demonstrations (rrs demo-data --joint-noise)")
    p.add_argument("--noisy-copies", type=int, default=0, metavar="K",
                   help="perturbed copies per layout (rrs demo-data --noisy-copies); "
                   "--episodes counts every copy")  # fmt: skip
    p.add_argument("--cache-frames", type=int, metavar="N",
                   help="decoded-frame cache of each training (rrs train --cache-frames)")
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    p.add_argument("--split", nargs="+", default=["all"])
    p.add_argument("--max-episodes", type=int, help="only the first N episodes of each split")
    p.add_argument("--no-open-loop", action="store_true", help="skip the open-loop errors")
    p.add_argument("--no-probe", action="store_true", help="skip the retarget probe")
    p.add_argument(
        "--no-closed-loop",
        action="store_true",
        help="skip the rollouts (open-loop and probe figures only)",
    )
    p.add_argument(
        "--resume", action="store_true", help="skip steps whose output already exists in --out"
    )
    p.add_argument("--data", metavar="DIR",
                   help="datasets directory (default OUT/data); share one between seeds' runs "
                   "to vary the training seed only")  # fmt: skip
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


def register_ablate_report(sub: Any) -> None:
    """Add ``rrs ablate-report`` to the subcommand parsers ``sub``."""
    p = sub.add_parser(
        "ablate-report",
        help="pool `rrs ablate` work directories (one per seed): success mean ± standard error",
    )
    p.add_argument("runs", nargs="+", help="`rrs ablate --out` directories (or their eval.json)")
    add_out_option(p, help="directory for pooled.md, pooled.json and pooled.png")
    add_json_option(p)
    p.set_defaults(func=cmd_ablate_report)
