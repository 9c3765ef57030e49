"""Where URDFs are: plain paths, or ``example-robot-data:<path>`` in the installed package.

``example-robot-data:<path>`` is ``<path>`` under the ``robots/`` folder of the installed
``example-robot-data`` package, so a dataset's ``meta/rain`` names a preset's URDF without a
machine's paths.
"""

from __future__ import annotations

import functools
import importlib.metadata
from pathlib import Path

from rrs.core.errors import ConfigError, DependencyError

ERD_PREFIX = "example-robot-data:"


@functools.cache
def example_robot_data_dir() -> Path:
    """The installed ``example-robot-data`` share directory (holds ``robots/``), looked up once.

    Raises:
        DependencyError: The package is not installed.
    """
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise DependencyError(
            "the preset URDFs come from example-robot-data; run `pip install example-robot-data`"
        ) from exc
    tail = "robots/panda_description/urdf/panda.urdf"
    for file in dist.files or ():
        if str(file).endswith(tail):
            return Path(str(dist.locate_file(file))).resolve().parents[3]
    raise DependencyError(f"example-robot-data is installed but has no {tail}")


def resolve_urdf(spec: str) -> Path:
    """The file of a URDF reference (a path, or ``example-robot-data:<path under robots/>``).

    Raises:
        ConfigError: The file does not exist.
    """
    if spec.startswith(ERD_PREFIX):
        path = example_robot_data_dir() / "robots" / spec[len(ERD_PREFIX) :]
    else:
        path = Path(spec).expanduser()
    if not path.is_file():
        raise ConfigError(f"URDF {spec!r} not found (looked at {path})")
    return path
