"""RRS: the Reference-based Retargeting Strategy and the ``rrs`` command line.

The maths (junction selection, Hermite approach, orientation interpolation,
action conversion, candidate rules) imports with numpy and scipy alone; toppra,
pinocchio, mujoco and lerobot load only in the modules that need them.
"""

from rrs.errors import ConfigError, DatasetError, DependencyError, RainError

__all__ = ["ConfigError", "DatasetError", "DependencyError", "RainError"]
__version__ = "0.1.0"
