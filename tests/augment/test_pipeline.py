"""rrs augment on the demo dataset: the stored label sets, their report, lerobot compatibility."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from rrs.augment import features as F
from rrs.augment.report_files import report_totals
from rrs.core.actions import integrate_ee_delta
from validators.loading import DatasetView, load_view
from validators.report import CheckStatus
from validators.validate import ValidateConfig, validate


@pytest.fixture(scope="module")
def view(augmented: Path) -> DatasetView:
    return load_view(augmented)


def test_every_accepted_label_set_passes_the_validators(augmented: Path) -> None:
    report = validate(ValidateConfig(dataset=augmented, progress=False))
    by_name = {r.name: r for r in report.results}
    assert report.ok, report.to_text()
    for name in (
        "label_sets.rules",
        "label_sets.chunks",
        "label_sets.gripper",
        "label_sets.report",
        "labels.masks",
        "trajectory.limits",
        "trajectory.continuity",
        "trajectory.saturation",
        "trajectory.workspace",
        "trajectory.min_distance",
    ):
        assert by_name[name].status is CheckStatus.PASS, by_name[name]
        assert by_name[name].checked > 50  # the demo has >100 label sets


def test_candidate_rules_hold_on_every_row(view: DatasetView) -> None:
    c, meta = view.columns, view.meta
    valid = c[F.VALID] > 0.5
    assert valid.any()
    for row, k in zip(*np.nonzero(valid), strict=True):
        ep = int(c["episode_index"][row])
        t = row - view.spans[ep][0]
        cur = int(c["label.subtask"][row])
        ref = view.subtask(ep, int(c[F.REFERENCE][row, k]))
        assert ref is not None and ref.index > cur  # future subtask of the same episode
        allowed = {"release", "close"} if c["label.hand_state"][row] == 1 else {"grasp", "close"}
        assert ref.action_type in allowed  # hand-state table
        cur_row = view.subtask(ep, cur)
        assert cur_row is not None
        original_next = cur if t <= cur_row.interaction_frame else cur + 1
        assert ref.index != original_next  # not the original completion edge
        ee = c["label.ee_pose"][view.episode_rows(ep), :3]
        assert np.linalg.norm(ee[ref.interaction_frame] - ee[t]) >= 0.03  # 3 cm rule
        assert meta.action_types[int(c[F.ACTION_TYPE][row, k])] == ref.action_type
        assert int(c[F.TARGET_ID][row, k]) == ref.target_id


def test_label_sets_follow_the_synthesised_trajectory(view: DatasetView) -> None:
    """Approach actions integrate from the EE pose at t to the junction; then the recording."""
    rep, c, space = view.report, view.columns, view.meta.action_space
    assert rep is not None
    checked = 0
    for i in np.flatnonzero(rep["accepted"])[::7]:
        ep, t, k = rep["episode"][i], rep["frame"][i], rep["slot"][i]
        rows = view.episode_rows(ep)
        ee, actions = c["label.ee_pose"][rows].astype(float), c["action"][rows]
        approach = np.asarray(rep["approach"][i], float).reshape(-1, 7)
        pos, _ = integrate_ee_delta(ee[t, :3], ee[t, 3:], approach, space=space)
        j = rep["junction_frame"][i]
        assert np.linalg.norm(pos[-1] - ee[j, :3]) < 1e-4  # reaches r_k*
        chunk = c[F.CHUNK][rows][t, k]
        n = min(len(approach), 16)
        np.testing.assert_allclose(chunk[:n], approach[:n], atol=1e-6)
        ref = view.subtask(ep, rep["subtask"][i])
        assert ref is not None
        tail = actions[j : ref.end + 1][: 16 - n]
        np.testing.assert_array_equal(chunk[n : n + len(tail), :6], tail[:, :6])
        if c["label.hand_state"][rows][t] == 0:  # the recorded gripper, unless holding
            np.testing.assert_array_equal(chunk[n : n + len(tail), 6], tail[:, 6])
        goal = ee[ref.interaction_frame]
        dist = np.exp(-10.0 * np.linalg.norm(ee[t, :3] - goal[:3]))  # S_dist, alpha 10 1/m
        assert c[F.DISTANCE][rows][t, k] == pytest.approx(dist, rel=1e-5)
        np.testing.assert_allclose(c[F.PLAN][rows][t, k, -1], goal[:3], atol=1e-6)
        checked += 1
    assert checked > 10


def test_report_lists_every_candidate_with_a_reason(view: DatasetView, augmented: Path) -> None:
    rep = view.report
    assert rep is not None
    accepted = np.asarray(rep["accepted"])
    assert int(accepted.sum()) == int((view.columns[F.VALID] > 0.5).sum())
    reasons = {r for r, a in zip(rep["reason"], accepted, strict=True) if not a}
    assert {"not_future", "hand_state", "original_edge"} <= reasons
    assert all(r == "" for r, a in zip(rep["reason"], accepted, strict=True) if a)
    # one row per frame and subtask row: every subtask is considered at every frame
    per_ep = {e: len(view.meta.episode_subtasks(e)) * (b - a) for e, (a, b) in view.spans.items()}
    assert len(rep["episode"]) == sum(per_ep.values())
    doc = json.loads((augmented / "meta/rain/rrs_report.json").read_text())
    assert report_totals(doc)["accepted"] == int(accepted.sum())
    assert [e["episode"] for e in doc["episodes"]] == sorted(view.spans)
    assert doc["settings"]["limits"]["source"] == "p99 of all episodes"


def test_lerobot_loads_it_with_stats_and_logical_shapes(augmented: Path) -> None:
    ds = open_dataset(augmented)
    meta = read_rain_meta(augmented)
    k = meta.label_params["K"]
    assert meta.shapes[F.CHUNK] == [k, 16, 7] and meta.shapes[F.PLAN] == [k, 8, 3]
    item = ds[len(ds) // 2]
    assert tuple(item[F.CHUNK].shape) == (k * 16 * 7,)
    for f in F.augment_features(7, k):
        assert f.name in ds.meta.stats, f.name
    episodes = pq.read_table(next((augmented / "meta/episodes").rglob("*.parquet")))
    assert f"stats/{F.VALID}/mean" in episodes.column_names
    mean = np.mean(load_view(augmented).columns[F.VALID], axis=0)
    np.testing.assert_allclose(ds.meta.stats[F.VALID]["mean"], mean, atol=1e-6)


def test_source_is_untouched(labelled: Path, augmented: Path) -> None:
    src = read_lerobot_info(labelled)
    assert not any(k.startswith("label.rrs.") for k in src.features)
    assert not (labelled / "meta/rain/rrs_candidates.json").exists()


def test_linear_ablation_rejects_kinks_and_passes_the_validators(
    labelled: Path, augmented: Path, tmp_path: Path
) -> None:
    """A line meets the reference at up to theta_max: the junction's acceleration spike is a
    rejection (limits_exceeded); what is accepted passes the same validators as RRS."""
    from rrs.augment import AugmentConfig, augment

    out = tmp_path / "linear"
    summary = augment(AugmentConfig(src=labelled, out=out, method="linear", progress=False))
    assert summary.rejections.get("limits_exceeded", 0) > 0
    report = validate(ValidateConfig(dataset=out, lerobot=False, progress=False))
    assert report.ok, report.to_text()
    methods = load_view(out).columns[F.METHOD]
    valid = load_view(out).columns[F.VALID] > 0.5
    assert set(methods[valid].tolist()) == {F.METHOD_CODES["linear"]}
    rrs_sets = int((load_view(augmented).columns[F.VALID] > 0.5).sum())
    assert 0 < summary.accepted != rrs_sets


def test_close_while_holding_never_drops_the_object(view: DatasetView) -> None:
    """The demo's close reference was recorded with an open hand; reused while holding, the
    gripper stays closed over the whole chunk, and a release before the interaction fails
    the gripper check."""
    from validators.label_sets import check_gripper, label_sets

    c, closed = view.columns, view.meta.action_space.gripper_closed
    sets = [
        s
        for s in label_sets(view)
        if s.reference.action_type == "close" and c["label.hand_state"][s.row] == 1
    ]
    assert len(sets) >= 3, "the demo has close-while-holding label sets"
    rows = [view.episode_rows(s.episode) for s in sets]
    recorded = [c["action"][r][s.junction_frame, 6] for r, s in zip(rows, sets, strict=True)]
    assert min(recorded) == view.meta.action_space.gripper_open  # what reuse would command
    for s in sets:
        np.testing.assert_array_equal(c[F.CHUNK][s.row, s.slot][:, 6], closed)
    assert check_gripper(view, sets).status is CheckStatus.PASS
    short = min(sets, key=lambda s: len(s.approach))  # the reused reference within the chunk
    assert len(short.approach) < 15
    c[F.CHUNK][short.row, short.slot, 15, 6] = view.meta.action_space.gripper_open
    try:
        res = check_gripper(view, sets)
    finally:
        c[F.CHUNK][short.row, short.slot, 15, 6] = closed
    assert res.status is CheckStatus.FAIL and "chunk step 15 commands a release" in res.details
