"""``rrs augment DATASET`` with no other flags: label sets from the recorded subtask table;
0 label sets is exit 3 with one line saying why."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from dataset_tools.rain_meta import read_rain_meta
from rrs.cli import main

pytestmark = pytest.mark.slow


def test_headline_command_writes_label_sets(
    demo_dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "demo"
    shutil.copytree(demo_dataset, src)
    assert main(["augment", str(src), "--quiet", "--json", str(tmp_path / "s.json")]) == 0
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["out"] == str(tmp_path / "demo_rrs")  # the default sibling
    assert summary["annotated_from"] == "meta/rain/subtasks.json"
    assert summary["accepted"] >= 30
    # the subtasks are the recorded table's, named as recorded
    out = read_rain_meta(tmp_path / "demo_rrs")
    assert [(s.target, s.interaction_frame) for s in out.subtasks] == [
        (s.target, s.interaction_frame) for s in read_rain_meta(demo_dataset).subtasks
    ]
    report = json.loads((tmp_path / "demo_rrs/meta/rain/rrs_report.json").read_text())
    junction = report["settings"]["junction"]
    assert junction["d_max_source"].startswith("diagonal of the EE box")
    assert 0.3 < junction["d_max"] < 2.0
    assert "annotated first from meta/rain/subtasks.json" in capsys.readouterr().out


def test_annotate_then_augment_equals_augment_alone(demo_dataset: Path, tmp_path: Path) -> None:
    """``rrs annotate SRC`` without --registry reads the recorded subtask table, as
    ``rrs augment SRC`` does when it annotates first: the two paths give the same label sets."""
    lab = tmp_path / "lab"
    assert main(["annotate", str(demo_dataset), "--out", str(lab), "--quiet"]) == 0
    assert [(s.target, s.target_id, s.interaction_frame) for s in read_rain_meta(lab).subtasks] \
        == [(s.target, s.target_id, s.interaction_frame)
            for s in read_rain_meta(demo_dataset).subtasks]  # fmt: skip
    two, one = tmp_path / "two.json", tmp_path / "one.json"
    assert main(["augment", str(lab), "--out", str(tmp_path / "a"), "--quiet", "--json",
                 str(two)]) == 0  # fmt: skip
    assert main(["augment", str(demo_dataset), "--out", str(tmp_path / "b"), "--quiet",
                 "--json", str(one)]) == 0  # fmt: skip
    got, want = json.loads(two.read_text()), json.loads(one.read_text())
    assert got["accepted"] == want["accepted"] > 0
    assert got["accepted_by_action_type"] == want["accepted_by_action_type"]


def test_unnamed_targets_exit_3_with_a_reason(
    demo_dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A recording without a named subtask table (like a real one) and no --registry."""
    src = tmp_path / "demo"
    shutil.copytree(demo_dataset, src)
    (src / "meta/rain/subtasks.json").write_text("[]")
    code = main(["augment", str(src), "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 3
    said = [line for line in err.splitlines() if line.startswith("rrs augment:")]
    assert len(said) == 1  # one line says why
    assert "0 label sets written: every target is unnamed" in said[0] and "--registry" in said[0]
    assert not (tmp_path / "o").exists()
