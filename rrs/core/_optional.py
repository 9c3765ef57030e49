"""The one place that imports optional heavy dependencies with a helpful error."""

from __future__ import annotations

import importlib
import sys
from types import ModuleType

from rrs.core.errors import DependencyError

# import name -> distribution / extra a user installs to get it
_PACKAGES = {
    "pinocchio": "pin",
    "toppra": "toppra",
    "mujoco": "mujoco",
    "torch": "torch",
    "lerobot": "lerobot",
    "transformers": "transformers",
    "mcap": "mcap",
    "mcap_ros2": "mcap-ros2-support",
    "example_robot_data": "example-robot-data",
    "cv2": "opencv-python-headless",
    "numba": "numba",
}


def require(module: str) -> ModuleType:
    """Import ``module`` or raise :class:`DependencyError` saying what to install.

    Args:
        module: Dotted import name, e.g. ``"pinocchio"`` or ``"lerobot.datasets"``.

    Returns:
        The imported module.
    """
    loaded = sys.modules.get(module)  # the hot paths (IK, timing) ask thousands of times
    if loaded is not None:
        return loaded
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        top = module.split(".")[0]
        dist = _PACKAGES.get(top, top)
        raise DependencyError(
            f"{module!r} is needed here but is not installed; run `pip install {dist}` "
            "(or install this toolkit with `pip install -e .`)"
        ) from exc
