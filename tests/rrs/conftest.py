"""Shared small inputs for the RRS tests: a Panda and a reference interaction."""

from __future__ import annotations

import numpy as np
import pytest

from dataset_tools.rain_meta import ActionSpace
from rrs.core.actions import ee_delta_actions, joint_absolute_actions
from rrs.core.retarget_types import Reference
from rrs.core.robot import PANDA_HOME, RobotModel

FPS = 20.0


@pytest.fixture(scope="session")
def panda() -> RobotModel:
    return RobotModel.panda()


def _smooth(m: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, m)
    return 10 * s**3 - 15 * s**4 + 6 * s**5  # rest to rest


@pytest.fixture(scope="session")
def reference_joints(panda: RobotModel) -> np.ndarray:
    q_a = np.array(PANDA_HOME) + [0.3, 0.1, 0.0, 0.2, 0.0, -0.1, 0.0]
    q_b = np.array(PANDA_HOME) + [-0.2, 0.35, 0.1, -0.1, 0.1, 0.25, 0.3]
    return q_a + _smooth(40)[:, None] * (q_b - q_a)


@pytest.fixture(scope="session")
def ee_reference(panda: RobotModel, reference_joints: np.ndarray) -> Reference:
    """A 2 s reach (EE-delta actions) down to an interaction at frame 36."""
    poses = [panda.fk(q) for q in reference_joints]
    pos = np.array([p for p, _ in poses])
    quats = np.array([q for _, q in poses])
    acts = ee_delta_actions(pos, quats, -1.0, space=ActionSpace()).actions
    acts = np.vstack([acts, [[0, 0, 0, 0, 0, 0, 1.0]]])
    return Reference(pos, quats, acts, FPS, interaction_index=36)


@pytest.fixture(scope="session")
def joint_reference(ee_reference: Reference, reference_joints: np.ndarray) -> Reference:
    acts = np.vstack([joint_absolute_actions(reference_joints, -1.0),
                      np.append(reference_joints[-1], 1.0)])  # fmt: skip
    return Reference(ee_reference.positions, ee_reference.quats, acts, FPS, 36,
                     joints=reference_joints)  # fmt: skip
