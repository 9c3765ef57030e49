"""RRS: the Reference-based Retargeting Strategy and the ``rrs`` command line.

The maths (junction selection, Hermite approach, orientation interpolation,
action conversion, candidate rules) imports with numpy and scipy alone; toppra,
pinocchio, mujoco and lerobot load only in the modules that need them.

The public maths API is reachable as ``rrs.<name>`` (e.g. ``rrs.select_junction``);
each name is imported from its module on first access, so ``import rrs`` stays light.
"""

from __future__ import annotations

import importlib
from typing import Any

from rrs.core.errors import ConfigError, DatasetError, DependencyError, RainError

# public name -> module that defines it (loaded on first attribute access)
_LAZY = {
    "select_junction": "rrs.core.junction",
    "JunctionResult": "rrs.core.junction",
    "JunctionStatus": "rrs.core.junction",
    "hermite_approach": "rrs.core.hermite",
    "hermite_curve": "rrs.core.hermite",
    "linear_approach": "rrs.core.hermite",
    "slerp": "rrs.core.orientation",
    "ee_delta_actions": "rrs.core.actions",
    "joint_absolute_actions": "rrs.core.actions",
    "Reference": "rrs.core.retarget_types",
    "ApproachState": "rrs.core.retarget_types",
    "ApproachMethod": "rrs.core.retarget_types",
    "RetargetConfig": "rrs.core.retarget_types",
    "RetargetResult": "rrs.core.retarget_types",
    "RetargetStatus": "rrs.core.retarget_types",
    "RETARGET_PRESETS": "rrs.core.retarget_types",
    "retarget_ee": "rrs.core.retarget",
    "retarget_joint": "rrs.core.retarget_joint",
    "CartesianLimits": "rrs.core.timing",
    "JointLimitsVA": "rrs.core.timing",
    "TimingStatus": "rrs.core.timing",
    "time_cartesian_path": "rrs.core.timing",
    "time_joint_path": "rrs.core.timing",
    "cartesian_limits_from_demos": "rrs.core.limits",
    "joint_limits_from_demos": "rrs.core.limits",
    "RobotModel": "rrs.core.robot",
    "panda_urdf_path": "rrs.core.robot",
    "RobotSpec": "rrs.core.robots",
    "ROBOT_PRESETS": "rrs.core.robots",
    "resolve_robot": "rrs.core.robots",
    "match_joints": "rrs.core.joint_names",
    "solve_ik": "rrs.core.ik",
    "solve_ik_path": "rrs.core.ik",
    "evaluate_candidates": "rrs.core.candidates",
    "CandidateDecision": "rrs.core.candidate_types",
    "CandidateRules": "rrs.core.candidate_types",
    "HandState": "rrs.core.candidate_types",
    "RejectReason": "rrs.core.candidate_types",
}

__all__ = ["ConfigError", "DatasetError", "DependencyError", "RainError", *_LAZY]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'rrs' has no attribute {name!r}")
