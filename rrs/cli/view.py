"""``rrs view``: one episode of a dataset as a rerun recording (``.rrd``).

Registered in :data:`rrs.cli.COMMANDS`; rerun and lerobot load inside the command.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rrs.cli.options import add_json_option, add_out_option, add_overwrite_option


def cmd_view(args: argparse.Namespace) -> Any:
    """``rrs view``: images, masks, plans, label sets, progress and subtasks in rerun."""
    from annotators.rerun_view import write_recording

    quality = None if args.raw_images else args.jpeg_quality
    summary = write_recording(Path(args.dataset), args.episode, out=Path(args.out),
                              overwrite=args.overwrite, jpeg_quality=quality)  # fmt: skip
    print(summary.to_text())
    return summary


def register_view(p: argparse.ArgumentParser) -> None:
    """Add ``rrs view``."""
    p.add_argument("dataset", help="LeRobot dataset (labels and meta/rain optional)")
    p.add_argument("--episode", type=int, required=True)
    add_out_option(p, help="the .rrd file to write (open it with `rerun FILE.rrd`)")
    p.add_argument("--jpeg-quality", type=int, default=90, help="camera images (default 90)")
    p.add_argument("--raw-images", action="store_true", help="log camera images uncompressed")
    add_overwrite_option(p)
    add_json_option(p)
    p.set_defaults(func=cmd_view)
