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

from rrs.errors import ConfigError, DatasetError, DependencyError, RainError

# public name -> module that defines it (loaded on first attribute access)
_LAZY = {
    "select_junction": "rrs.junction",
    "JunctionResult": "rrs.junction",
    "JunctionStatus": "rrs.junction",
    "hermite_approach": "rrs.hermite",
    "hermite_curve": "rrs.hermite",
    "linear_approach": "rrs.hermite",
    "slerp": "rrs.orientation",
    "ee_delta_actions": "rrs.actions",
    "joint_absolute_actions": "rrs.actions",
    "Reference": "rrs.retarget_types",
    "ApproachState": "rrs.retarget_types",
    "ApproachMethod": "rrs.retarget_types",
    "RetargetConfig": "rrs.retarget_types",
    "RetargetResult": "rrs.retarget_types",
    "RetargetStatus": "rrs.retarget_types",
    "RETARGET_PRESETS": "rrs.retarget_types",
    "retarget_ee": "rrs.retarget",
    "retarget_joint": "rrs.retarget_joint",
    "CartesianLimits": "rrs.timing",
    "JointLimitsVA": "rrs.timing",
    "TimingStatus": "rrs.timing",
    "time_cartesian_path": "rrs.timing",
    "time_joint_path": "rrs.timing",
    "cartesian_limits_from_demos": "rrs.limits",
    "joint_limits_from_demos": "rrs.limits",
    "RobotModel": "rrs.robot",
    "panda_urdf_path": "rrs.robot",
    "RobotSpec": "rrs.robots",
    "ROBOT_PRESETS": "rrs.robots",
    "resolve_robot": "rrs.robots",
    "match_joints": "rrs.joint_names",
    "solve_ik": "rrs.ik",
    "solve_ik_path": "rrs.ik",
    "evaluate_candidates": "rrs.candidates",
    "CandidateDecision": "rrs.candidate_types",
    "CandidateRules": "rrs.candidate_types",
    "HandState": "rrs.candidate_types",
    "RejectReason": "rrs.candidate_types",
}

__all__ = ["ConfigError", "DatasetError", "DependencyError", "RainError", *_LAZY]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'rrs' has no attribute {name!r}")
