"""Per-frame labels on the annotated demo dataset: plan, progress (Eq. 5), chunks, EE pose."""

from __future__ import annotations

import numpy as np
import pytest
from annotator_cases import Annotated
from scipy.spatial.transform import Rotation

from annotators.chunks import action_chunks
from annotators.plan import plan_waypoints
from annotators.progress import completion, s_align, s_dist
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from dataset_tools.segmentation import read_segmentation


def _episode(labels: dict[str, np.ndarray], key: str, e: int) -> np.ndarray:
    return labels[key][labels["episode_index"] == e]


def test_plan_ends_exactly_at_the_interaction_point(
    annotated: Annotated, labels: dict[str, np.ndarray]
) -> None:
    meta = read_rain_meta(annotated.out)
    for e in range(3):
        ee = _episode(labels, "label.ee_pose", e)[:, :3]
        plan = _episode(labels, "label.plan", e).reshape(-1, 8, 3)
        for s in meta.episode_subtasks(e):
            goal = ee[s.interaction_frame]
            np.testing.assert_array_equal(
                plan[s.start : s.end + 1, -1], np.tile(goal, (s.end - s.start + 1, 1))
            )
            after = plan[s.interaction_frame : s.end + 1]
            np.testing.assert_array_equal(after, np.broadcast_to(goal, after.shape))


def test_plan_waypoints_are_evenly_timed_ee_positions() -> None:
    pos = np.stack([np.arange(20.0), np.zeros(20), np.arange(20.0) ** 2], axis=1)
    plan = plan_waypoints(pos, np.array([2, 12, 15]), 12, points=4)
    # t = 2, i = 12: times 4.5, 7, 9.5, 12; x is linear in time, z interpolates the squares
    np.testing.assert_allclose(plan[0, :, 0], [4.5, 7.0, 9.5, 12.0])
    np.testing.assert_allclose(plan[0, 0, 2], 0.5 * (16 + 25))
    np.testing.assert_array_equal(plan[1], np.tile(pos[12], (4, 1)))
    np.testing.assert_array_equal(plan[2], np.tile(pos[12], (4, 1)))


def test_eq5_on_hand_computed_poses() -> None:
    p_ee = np.array([[0.3, 0.0, 0.2], [0.4, 0.0, 0.2], [0.3, 0.1, 0.3]])
    p_g = np.array([0.3, 0.0, 0.2])
    np.testing.assert_allclose(s_dist(p_ee, p_g, 10.0), [1.0, np.exp(-1.0), np.exp(-np.sqrt(2))])
    q_g = Rotation.from_euler("x", np.pi).as_quat()
    angles = np.array([0.0, np.pi / 3, np.pi / 2, np.pi])
    q_ee = (
        Rotation.from_rotvec(angles[:, None] * [[0, 0, 1.0]]) * Rotation.from_quat(q_g)
    ).as_quat()
    # tr(R_ee^T R_g) = 1 + 2 cos(theta) for a relative rotation by theta
    np.testing.assert_allclose(s_align(q_ee, q_g), [1.0, 0.75, 0.5, 0.0], atol=1e-12)


def test_progress_labels_equal_eq5_on_the_dataset(
    annotated: Annotated, labels: dict[str, np.ndarray]
) -> None:
    meta = read_rain_meta(annotated.out)
    assert meta.label_params["alpha"] == 10.0
    for e in range(3):
        ee = _episode(labels, "label.ee_pose", e).astype(np.float64)
        dist, align = _episode(labels, "label.distance", e), _episode(labels, "label.alignment", e)
        for s in meta.episode_subtasks(e):
            f = np.arange(s.start, s.end + 1)
            g = ee[s.interaction_frame]
            d = np.exp(-10.0 * np.linalg.norm(ee[f, :3] - g[:3], axis=1))
            r_ee, r_g = (
                Rotation.from_quat(ee[f, 3:]).as_matrix(),
                Rotation.from_quat(g[3:]).as_matrix(),
            )
            a = 0.5 * (1 + (np.trace(np.swapaxes(r_ee, 1, 2) @ r_g, axis1=1, axis2=2) - 1) / 2)
            np.testing.assert_allclose(dist[f], d, atol=1e-6)
            np.testing.assert_allclose(align[f], a, atol=1e-5)
            assert dist[s.interaction_frame] == pytest.approx(1.0)


def test_completion_is_monotone_over_the_recorded_window(
    annotated: Annotated, labels: dict[str, np.ndarray]
) -> None:
    meta = read_rain_meta(annotated.out)
    assert meta.label_params["completion_window"] == pytest.approx(0.45)  # the default
    for e in range(3):
        y = _episode(labels, "label.completion", e)
        for s in meta.episode_subtasks(e):
            ys = y[s.start : s.end + 1]
            assert np.all(np.diff(ys) >= 0)
            assert ys.sum() == 10  # 0.45 s at 20 Hz: frames end-9 .. end
    np.testing.assert_array_equal(completion(np.arange(10), 9, 20.0, 0.1), [0] * 7 + [1] * 3)


def test_action_chunks_pad_past_the_episode_end(labels: dict[str, np.ndarray]) -> None:
    actions = _episode(labels, "action", 0)
    chunk = _episode(labels, "label.action_chunk", 0).reshape(-1, 16, 7)
    pad = _episode(labels, "label.action_chunk_pad", 0)
    n = len(actions)
    np.testing.assert_array_equal(chunk[10], actions[10:26])
    assert pad[: n - 15].sum() == 0
    np.testing.assert_array_equal(pad[-1], [0] + [1] * 15)
    np.testing.assert_array_equal(chunk[-1], np.tile(actions[-1], (16, 1)))
    c, p = action_chunks(np.arange(3.0)[:, None], size=4)
    np.testing.assert_array_equal(c[1, :, 0], [1, 2, 2, 2])
    np.testing.assert_array_equal(p[1], [0, 0, 1, 1])


def test_ee_pose_matches_the_simulators_tcp(
    annotated: Annotated, labels: dict[str, np.ndarray]
) -> None:
    from examples.sim import TabletopSim

    rows = [0, 85, 300, 700]
    with TabletopSim() as sim:
        for r in rows:
            sim.set_state(labels["label.sim_state"][r])
            pos, quat = sim.ee_pose()
            ee = labels["label.ee_pose"][r].astype(np.float64)
            np.testing.assert_allclose(ee[:3], pos, atol=2e-4)
            angle = (Rotation.from_quat(ee[3:]).inv() * Rotation.from_quat(quat)).magnitude()
            assert angle < 1e-3


def test_target_masks_are_non_empty_wherever_the_target_is_visible(
    annotated: Annotated, labels: dict[str, np.ndarray]
) -> None:
    truth = read_rain_meta(annotated.src)
    gt_target = np.zeros(len(labels["index"]), dtype=np.int64)
    for s in truth.subtasks:
        first = int(np.flatnonzero(labels["episode_index"] == s.episode)[0])
        gt_target[first + s.start : first + s.end + 1] = s.target_id
    np.testing.assert_array_equal(labels["label.target_id"], gt_target)
    ds = open_dataset(annotated.out)
    for view in ("agentview", "wrist"):
        # visibility from the simulator's own segmentation of the source, the mask from
        # what annotate wrote and the target it labelled: the two must agree pixel for pixel
        truth = read_segmentation(annotated.src, view)
        ids = read_segmentation(annotated.out, view)
        assert len(ids) == ds.num_frames
        visible = (truth == gt_target[:, None, None]).any(axis=(1, 2))
        mask = ids == labels["label.target_id"][:, None, None]
        assert np.all(mask.any(axis=(1, 2))[visible])
        np.testing.assert_array_equal(mask, truth == gt_target[:, None, None])
        if view == "agentview":
            assert visible.mean() > 0.95  # the fixed camera sees the target almost always
