"""Every output path of a parsed command line against every input path, before it runs.

The library writers apply the full policy of :mod:`dataset_tools.output_paths` to their
``--out``; this adds the overlap rule for the single-file outputs (``--json``,
``--table``, ``--plot``) and for commands that have no library-side check, so that any
command using the usual option names (including new ones) never writes into its inputs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dataset_tools.output_paths import check_no_overlap

#: ``argparse`` destinations that name inputs (files or folders the command reads).
INPUTS = ("source", "src", "dataset", "datasets", "bags", "config", "registry", "boxes", "merge",
          "checkpoints", "split", "robot", "runs")  # fmt: skip
#: Destinations that name outputs.
OUTPUTS = ("out", "output_dir", "json", "table", "plot")


def _paths(value: object) -> list[Path]:
    items = value if isinstance(value, (list, tuple)) else [value]
    return [Path(v) for v in items if isinstance(v, (str, Path)) and Path(v).exists()]


def command_inputs(args: argparse.Namespace) -> list[Path]:
    """The existing files and folders named by the input options of ``args``."""
    return [p for k in INPUTS for p in _paths(getattr(args, k, None))]


def check_command_paths(args: argparse.Namespace) -> None:
    """Raise :class:`~rrs.core.errors.ConfigError` when an output overlaps an input."""
    inputs = command_inputs(args)
    for key in OUTPUTS:
        value = getattr(args, key, None)
        if isinstance(value, (str, Path)):
            check_no_overlap(value, inputs)
