"""The options every ``rrs`` command shares, each written one way.

``--json PATH`` (the command's summary as JSON), ``--out DIR``, ``--overwrite``,
``--quiet`` and the engine options (:func:`engine_options`). Command modules add them with
these functions so that names, help texts and the JSON encoding agree across commands;
:func:`write_json` is the only JSON writer.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

from dataset_tools.output_paths import atomic_write_text
from rrs.cli.config_options import ConfigOptions, Flag


def add_json_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--json PATH``: also write the command's summary there as JSON."""
    parser.add_argument("--json", metavar="PATH", help="also write the summary as JSON")


def add_out_option(
    parser: argparse.ArgumentParser,
    *,
    help: str = "output dataset directory",
    required: bool = True,
    aliases: tuple[str, ...] = (),
    dest: str = "out",
) -> None:
    """Add ``--out DIR`` (and any older spellings in ``aliases``, e.g. ``--output-dir``)."""
    parser.add_argument("--out", *aliases, dest=dest, required=required, metavar="DIR", help=help)


def add_overwrite_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--overwrite``: replace an existing output instead of refusing."""
    parser.add_argument("--overwrite", action="store_true", help="replace an existing --out")


def add_quiet_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--quiet``: no progress bars (the summary is still printed)."""
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def engine_options() -> ConfigOptions:
    """``--engine local|ray``, ``--workers N`` and ``--ray-address ADDR`` (where episode jobs
    run), from :class:`dataset_tools.engine.Engine`."""
    from dataset_tools.engine import ENGINES, Engine

    return ConfigOptions(Engine, exclude={"max_retries": "the Python API (Ray retries, 3)"},
                         flags={"kind": Flag("--engine", choices=ENGINES),
                                "ray_address": Flag(metavar="ADDR")})  # fmt: skip


def to_jsonable(summary: Any) -> Any:
    """``summary`` as plain data: a dataclass instance via ``asdict``, an object with
    ``to_dict()`` via that, anything else as is."""
    if dataclasses.is_dataclass(summary) and not isinstance(summary, type):
        return dataclasses.asdict(summary)
    to_dict = getattr(summary, "to_dict", None)
    return to_dict() if callable(to_dict) else summary


def write_json(path: str | Path | None, summary: Any) -> None:
    """Write ``summary`` to ``path`` as sorted, indented JSON; nothing when either is ``None``.

    Values JSON does not know (paths, enums) are written as their ``str``.
    """
    if path is None or summary is None:
        return
    text = json.dumps(to_jsonable(summary), indent=2, sort_keys=True, default=str)
    atomic_write_text(path, text + "\n")
