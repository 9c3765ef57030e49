"""``rrs import-mcap``, ``convert-v21``, ``info``, ``merge``, ``split``, ``delete-episodes``,
``reattach``.

Registrars for :data:`rrs.cli.COMMANDS`; the library functions are imported inside each
command so that building the parser stays light.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rrs.cli.options import add_json_option, add_out_option, add_overwrite_option, add_quiet_option
from rrs.core.errors import ConfigError, DatasetError


def cmd_import_mcap(args: argparse.Namespace) -> Any:
    """``rrs import-mcap``: ROS 2 MCAP recordings -> LeRobot v3 dataset with meta/rain."""
    from dataset_tools.mapping import load_mapping
    from dataset_tools.mcap_import import import_mcap
    from dataset_tools.output_paths import check_output_path

    check_output_path(args.out, overwrite=args.overwrite, inputs=[*args.bags, args.config])
    summary = import_mcap(args.bags, load_mapping(args.config), out=Path(args.out),
                          overwrite=args.overwrite, progress=not args.quiet,
                          repo_id=args.repo_id, inputs=[args.config])  # fmt: skip
    print(summary.to_text())
    return summary


def register_import_mcap(p: argparse.ArgumentParser) -> None:
    """Add ``rrs import-mcap``."""
    p.add_argument("bags", nargs="+", help="MCAP files or rosbag2 folders (ros2 bag record's, "
                   "split files read in order); one episode each unless markers split it")
    p.add_argument("--config", required=True, help="mapping file (YAML or TOML)")
    add_out_option(p, help="output dataset directory (must not exist)")
    p.add_argument("--repo-id", default=None, help="dataset id stored in the metadata")
    add_overwrite_option(p)
    add_quiet_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_import_mcap)


def cmd_convert_v21(args: argparse.Namespace) -> Any:
    """``rrs convert-v21``: a LeRobot v2.1 dataset as a new v3.0 dataset (SRC unchanged)."""
    from dataset_tools.v21_convert import convert_v21

    summary = convert_v21(args.src, args.out, overwrite=args.overwrite)
    print(summary.to_text())
    return summary


def register_convert_v21(p: argparse.ArgumentParser) -> None:
    """Add ``rrs convert-v21``."""
    p.add_argument("src", help="a LeRobot v2.1 dataset (meta/info.json codebase_version v2.1)")
    add_out_option(p, help="the v3.0 dataset to write (a new folder; SRC is not changed)")
    add_overwrite_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_convert_v21)


def cmd_info(args: argparse.Namespace) -> Any:
    """``rrs info``: episodes, frames, features, labels, RRS acceptance, disk size."""
    from dataset_tools.info import dataset_info

    info = dataset_info(args.dataset)
    print(info.to_text())
    if info.problems:
        raise DatasetError(f"{args.dataset}: {len(info.problems)} input problem(s), listed above")
    return info


def register_info(p: argparse.ArgumentParser) -> None:
    """Add ``rrs info``."""
    p.add_argument("dataset", help="dataset directory")
    add_json_option(p)
    p.set_defaults(func=cmd_info)


def cmd_merge(args: argparse.Namespace) -> Any:
    """``rrs merge``: datasets -> one, RAIN metadata merged."""
    from dataset_tools.edit import merge_datasets

    summary = merge_datasets(args.datasets, out=args.out, overwrite=args.overwrite)
    print(summary.to_text())
    return summary


def register_merge(p: argparse.ArgumentParser) -> None:
    """Add ``rrs merge``."""
    p.add_argument("datasets", nargs="+", help="dataset directories, in episode order")
    add_out_option(p)
    add_overwrite_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_merge)


def parse_episodes(text: str) -> list[int]:
    """``"0-3,7,9"`` -> ``[0, 1, 2, 3, 7, 9]``."""
    out: list[int] = []
    try:
        for part in filter(None, (s.strip() for s in text.split(","))):
            a, _, b = part.partition("-")
            out += list(range(int(a), int(b) + 1)) if b else [int(a)]
    except ValueError as exc:
        raise ConfigError(f"episodes {text!r}: expected e.g. 0-3,7,9") from exc
    return out


def parse_splits(items: list[str]) -> dict[str, float | list[int]]:
    """``["train=0.8", "val=0.2"]`` or ``["a=0-4", "b=5,6"]`` -> split specification."""
    out: dict[str, float | list[int]] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise ConfigError(f"split {item!r}: expected NAME=FRACTION or NAME=EPISODES")
        out[name] = float(value) if "." in value else parse_episodes(value)
    return out


def cmd_split(args: argparse.Namespace) -> Any:
    """``rrs split``: one dataset -> OUT/<name> per split."""
    from dataset_tools.edit import split_dataset

    summary = split_dataset(args.dataset, parse_splits(args.splits), out=args.out,
                            overwrite=args.overwrite)  # fmt: skip
    print(summary.to_text())
    return summary


def register_split(p: argparse.ArgumentParser) -> None:
    """Add ``rrs split``."""
    p.add_argument("dataset", help="dataset directory")
    p.add_argument(
        "splits",
        nargs="+",
        metavar="NAME=SPEC",
        help="train=0.8 val=0.2 (fractions, with a dot) or a=0-9 b=10,12 (episodes)",
    )
    add_out_option(p, help="directory that receives one dataset per split")
    add_overwrite_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_split)


def cmd_delete_episodes(args: argparse.Namespace) -> Any:
    """``rrs delete-episodes``: a copy without some episodes."""
    from dataset_tools.edit import delete_episodes

    summary = delete_episodes(args.dataset, parse_episodes(args.episodes), out=args.out,
                              overwrite=args.overwrite)  # fmt: skip
    print(summary.to_text())
    return summary


def register_delete_episodes(p: argparse.ArgumentParser) -> None:
    """Add ``rrs delete-episodes``."""
    p.add_argument("dataset", help="dataset directory")
    p.add_argument("--episodes", required=True, help="episodes to delete, e.g. 0-3,7")
    add_out_option(p)
    add_overwrite_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_delete_episodes)


def cmd_reattach(args: argparse.Namespace) -> Any:
    """``rrs reattach``: meta/rain of the source(s) onto a dataset lerobot's edit tools wrote."""
    from dataset_tools.rain_reattach import reattach

    summary = reattach(args.dataset, args.source, out=args.out, overwrite=args.overwrite)
    print(summary.to_text())
    return summary


def register_reattach(p: argparse.ArgumentParser) -> None:
    """Add ``rrs reattach``."""
    p.add_argument("dataset", help="the dataset lerobot wrote (delete, split, merge, remove)")
    p.add_argument(
        "--source",
        action="append",
        required=True,
        help="the dataset(s) it came from; repeat, in merge order, for a merge",
    )
    add_out_option(p)
    add_overwrite_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_reattach)
