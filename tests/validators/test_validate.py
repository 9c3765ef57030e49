"""rrs validate on the augmented demo: it passes, replays, and catches tampered labels."""

from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from dataset_tools import schema
from examples.replay_scene import open_scene
from rrs.cli import main
from validators.label_sets import check_chunks, check_report, check_rules, label_sets
from validators.labels import check_completion, check_finite, check_plan_endpoints
from validators.loading import DatasetView, load_view
from validators.report import CheckStatus
from validators.validate import ValidateConfig, replay_sample, validate


@pytest.fixture(scope="module")
def view(augmented: Path) -> DatasetView:
    return load_view(augmented)


def _tampered(view: DatasetView) -> DatasetView:
    v = copy.copy(view)
    v.columns = {k: a.copy() for k, a in view.columns.items()}
    v.report = copy.deepcopy(view.report)
    return v


def test_replay_of_a_stratified_sample(augmented: Path) -> None:
    report = validate(
        ValidateConfig(dataset=augmented, replay=6, lerobot=False, progress=False, scene=open_scene)
    )
    replay = next(r for r in report.results if r.name == "replay.success")
    assert replay.checked == 6 and replay.status is not CheckStatus.FAIL, report.to_text()
    for kind in ("grasp", "release", "close"):  # round-robin over the three action types
        assert report.replay[f"action_type={kind}"]["trials"] == 2
    assert report.replay["method=rrs"]["trials"] == 6
    assert replay.figures["rate"] == report.replay["method=rrs"]["rate"]


def test_sample_is_seeded_and_round_robin(view: DatasetView) -> None:
    sets = list(label_sets(view))
    a, b = replay_sample(sets, 5, 0), replay_sample(sets, 5, 0)
    assert [s.label for s in a] == [s.label for s in b]
    types = [s.reference.action_type for s in a]
    assert types[:3] == sorted(set(types))  # close, grasp, release, then again


def test_tampered_labels_fail(view: DatasetView) -> None:
    v = _tampered(view)
    v.columns["label.plan"][10, 3, 1] = np.nan
    assert check_finite(v).status is CheckStatus.FAIL
    v = _tampered(view)
    rows = v.episode_rows(1)
    y = v.columns["label.completion"][rows]
    end = v.meta.episode_subtasks(1)[0].end
    y[end] = 0.0  # completion drops at the subtask's last frame
    assert "episode 1 frame" in check_completion(v).details
    v = _tampered(view)
    v.columns["label.plan"][5, -1] += 0.01
    assert check_plan_endpoints(v).status is CheckStatus.FAIL


def test_tampered_label_sets_fail(view: DatasetView) -> None:
    rules = {
        "empty_actions": ["close", "grasp"],
        "holding_actions": ["close", "release"],
        "min_distance": 0.03,
    }
    assert check_rules(view, list(label_sets(view)), rules).status is CheckStatus.PASS
    v = _tampered(view)
    assert v.report is not None
    i = v.report["accepted"].index(True)
    row = v.spans[v.report["episode"][i]][0] + v.report["frame"][i]
    v.report["subtask"][i] = int(v.columns["label.subtask"][row])  # the current subtask
    sets = list(label_sets(v))
    assert "is not after the current" in check_rules(v, sets, rules).details
    assert check_report(v, sets).status is CheckStatus.FAIL
    v = _tampered(view)
    assert v.report is not None
    v.report["approach"][i] = [a + 0.01 for a in v.report["approach"][i]]
    assert "chunk differs by 1.00e-02" in check_chunks(v, list(label_sets(v))).details
    v = _tampered(view)
    v.columns[schema.RRS_VALID][row, 3] = 1.0  # a valid slot the report does not know
    assert "valid but not in the report" in check_report(v, list(label_sets(v))).details


def test_cli_exit_codes_and_json(augmented: Path, tmp_path: Path) -> None:
    out = tmp_path / "ok.json"
    assert main(["validate", str(augmented), "--json", str(out), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert doc["ok"] and doc["counts"]["fail"] == 0
    broken = tmp_path / "broken"
    shutil.copytree(augmented, broken)
    info_path = broken / "meta/rain/info.json"
    info = json.loads(info_path.read_text())
    info["shapes"][schema.RRS_PLAN] = [4, 9, 3]  # does not match the stored K * 8 * 3
    info_path.write_text(json.dumps(info))
    bad = tmp_path / "bad.json"
    assert main(["validate", str(broken), "--json", str(bad), "--quiet"]) == 2
    doc = json.loads(bad.read_text())
    failed = {r["name"] for r in doc["results"] if r["status"] == "fail"}
    assert not doc["ok"] and "schema.meta_rain" in failed
