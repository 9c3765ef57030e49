"""The joint checks (:mod:`validators.joint_trajectory`) on every label set of a dataset.

For a joint-absolute dataset the arm's kinematics come from the ``robot`` entry of
``meta/rain`` (URDF, EE frame, arm joints, units; :class:`rrs.core.robots.RobotSpec`), its
joints are found in ``observation.state`` and ``action`` by name
(:func:`rrs.core.joint_names.match_joints`), and the limits from the URDF and the joint limits
``rrs augment`` recorded. Everything is converted to URDF radians before checking.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from validators.joint_trajectory import (
    JOINT_CHECKS,
    JointLabelSet,
    JointTolerances,
    check_joint_label_set,
)
from validators.label_sets import LabelSetRef
from validators.loading import DatasetView
from validators.report import CheckResult, tally_per_check


def _names(view: DatasetView, key: str) -> list[str] | None:
    return list(view.info.features[key].names) or None


class JointReader:
    """The robot of a joint-absolute dataset, as the checks read it."""

    def __init__(self, view: DatasetView) -> None:
        from rrs.core.joint_names import match_joints
        from rrs.core.robot import RobotModel
        from rrs.core.robots import spec_from_dict

        self.spec = spec_from_dict(view.meta.robot)
        self.model = RobotModel.from_spec(self.spec)
        self.state = match_joints(self.spec, _names(view, schema.STATE), feature=schema.STATE)
        self.action = match_joints(self.spec, _names(view, schema.ACTION), feature=schema.ACTION)

    def arm(self, actions: NDArray[Any]) -> NDArray[np.float64]:
        """Arm columns of ``action`` rows (T, A) in URDF radians (T, n)."""
        return np.asarray(self.spec.arm_to_rad(self.action.arm_values(np.atleast_2d(actions))))

    def fk(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """EE position (3,) m of joints (n,) rad."""
        return np.asarray(self.model.fk(q)[0])


def joint_tolerances(view: DatasetView, reader: JointReader) -> JointTolerances:
    """Limits of the URDF and the joint limits recorded by ``rrs augment``."""
    rec = (view.report_doc or {}).get("settings", {}).get("joint_limits", {})
    lim = reader.model.limits
    return JointTolerances(
        lower=np.asarray(lim.lower, float),
        upper=np.asarray(lim.upper, float),
        velocity=np.asarray(rec.get("velocity", lim.velocity), float),
        acceleration=np.asarray(rec.get("acceleration", lim.acceleration), float),
        fps=view.info.fps,
        joint_gap=float(rec.get("joint_gap", 1e-4)),
        ik_residual=float(rec.get("ik_residual", 5e-3)),
        reach=float(rec.get("reach", 1e-3)),
    )


def joint_label_set(view: DatasetView, reader: JointReader, s: LabelSetRef) -> JointLabelSet:
    """One label set, every joint in URDF radians."""
    c = view.columns
    rows = view.episode_rows(s.episode)
    ee = c[schema.EE_POSE][rows][:, :3].astype(np.float64)
    state = np.asarray(c[schema.STATE][rows], np.float64)
    j, start = s.junction_frame, s.reference.start
    q_start = np.asarray(reader.spec.arm_to_rad(reader.state.arm_values(state[[s.frame, start]])))
    commands = reader.arm(c[schema.ACTION][rows][max(j - 2, start) : s.reference.end + 1])
    if j - 2 < start:  # k* = 1: the pose before the junction is the measured start
        commands = np.vstack([q_start[1:], commands])
    return JointLabelSet(
        label=s.label,
        start_joints=q_start[0],
        approach=reader.arm(s.approach),
        recorded=commands,
        start_position=ee[s.frame],
        method=s.method,
    )


def check_joint_sets(view: DatasetView, sets: list[LabelSetRef]) -> list[CheckResult]:
    """The joint checks, one result per check over all label sets."""
    reader = JointReader(view)
    tol = joint_tolerances(view, reader)
    outcomes = (
        check_joint_label_set(joint_label_set(view, reader, s), tol, reader.fk) for s in sets
    )
    return tally_per_check("trajectory", outcomes, JOINT_CHECKS, what="label sets")
