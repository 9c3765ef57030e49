"""A joint-absolute label set on a hand-made episode whose joints are recorded in degrees."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from dataset_tools.rain_meta import ActionSpace, RainMeta, Subtask
from rrs.augment.config import AugmentConfig
from rrs.augment.inputs import EpisodeData
from rrs.augment.joint_label_set import joint_references, try_joint
from rrs.augment.joint_space import JointSpace
from rrs.augment.run_settings import build_settings
from rrs.core.robot import PANDA_HOME
from rrs.core.robots import PRESETS
from validators.joint_trajectory import JointLabelSet, check_joint_label_set

FPS = 20.0
LEAD = 2  # the commands lead the measured joints by two frames (a leader arm)


def _smooth(m: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, m)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


@pytest.fixture(scope="module")
def episode() -> tuple[EpisodeData, JointSpace]:
    """Frames 0-39 reach over, 40-89 a grasp reach; state and action in degrees."""
    spec = dataclasses.replace(PRESETS["panda"], joint_units="deg")
    js = JointSpace(spec.to_dict(), tuple(range(7)), tuple(range(7)), 7, 8)
    model = js.model()
    home = np.array(PANDA_HOME)
    q_a, q_b = home + [0.4, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0], home + [0.1, 0.2, 0.0, -0.1, 0, 0.2, 0]
    q_c = home + [-0.3, 0.35, 0.1, -0.2, 0.1, 0.3, 0.3]
    q = np.vstack([q_a + _smooth(40)[:, None] * (q_b - q_a),
                   q_b + _smooth(50)[:, None] * (q_c - q_b)])  # fmt: skip
    cmd = q[np.minimum(np.arange(len(q)) + LEAD, len(q) - 1)]
    grip = np.where(np.arange(len(q)) >= 80, 0.0, 0.08)
    actions = np.hstack([np.rad2deg(cmd), grip[:, None]])
    ee = np.array([np.concatenate(model.fk(qi)) for qi in q])
    rows = (
        Subtask(0, 0, 0, 39, 35, "grasp", "a", 1),
        Subtask(0, 1, 40, 89, 82, "grasp", "b", 2),
    )
    ep = EpisodeData(0, 0, ee, actions, np.zeros(90, np.int64), np.zeros(90, np.int64), rows,
                     ((),), joints=q)  # fmt: skip
    return ep, js


def test_chunk_in_degrees_continues_the_recorded_commands(
    episode: tuple[EpisodeData, JointSpace],
) -> None:
    ep, js = episode
    meta = RainMeta(action_space=ActionSpace("joint_absolute", 1.0, 1.0, 0.08, 0.0),
                    objects={1: "a", 2: "b"})  # fmt: skip
    st = build_settings(AugmentConfig(src=Path("."), out=Path("o")), meta, [ep], FPS, js)
    assert st.joint_checks is not None
    np.testing.assert_allclose(st.joint_checks.velocity, js.model().limits.velocity)  # URDF
    s = ep.subtasks[1]
    refs = joint_references(ep, js, FPS)
    ls, reason, msg = try_joint(ep, 10, s, st, refs)
    assert ls is not None, (reason, msg)
    k = ls.junction_frame - s.start
    approach = ls.approach_actions.astype(np.float64)
    # the chunk is in the dataset's units (degrees) and continues the recorded commands:
    # the last approach target is a_{k*-1}, then a_{k*}, a_{k*+1}, ... unchanged
    np.testing.assert_allclose(approach[-1], ep.actions[s.start + k - 1], atol=1e-3)
    n = min(len(approach), 16)
    np.testing.assert_array_equal(ls.chunk[:n], ls.approach_actions[:n])
    tail = ep.actions[s.start + k : s.end + 1][: 16 - n]
    np.testing.assert_allclose(ls.chunk[n : n + len(tail)], tail, atol=1e-4)
    assert np.abs(approach[:, :7]).max() > 10.0  # degrees, not radians
    np.testing.assert_allclose(approach[:, 7], 0.08, rtol=1e-6)  # empty hand: open (float32)
    # the checker's view of the stored chunk passes, and a radians chunk would not
    model = js.model()
    cmd = np.deg2rad(ep.actions[s.start + k - 2 : s.end + 1, :7])
    check = JointLabelSet("t", ep.joints[10], np.deg2rad(approach[:, :7]), cmd, ep.ee[10, :3],
                          "rrs")  # fmt: skip
    out = check_joint_label_set(check, st.joint_checks, lambda q: model.fk(q)[0])
    assert all(m == "" for _, m in out.values()), out
    bad = dataclasses.replace(check, approach=approach[:, :7])  # degrees read as radians
    assert check_joint_label_set(bad, st.joint_checks, lambda q: model.fk(q)[0])["reaches"][1]
