"""Stand-ins recorded with a person's habits at the leader (part-way opening, a staged close
with a pause, a small release opening, the empty gripper closed afterwards), for both arms:
annotate finds every grasp and release within 5 frames of the demonstrator's truth with no
gripper flags, and the robot's nominal range alone misses them on the SO-101."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from annotators.annotate import AnnotateConfig, annotate
from dataset_tools.rain_meta import read_rain_meta
from examples.demo_data import DemoDataConfig, generate
from examples.operator import STYLES
from rrs.core.errors import DatasetError

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]  # fixtures render demos
TOLERANCE = 5  # frames


@pytest.fixture(scope="module", params=["panda", "so101"])
def person(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("person") / request.param
    generate(DemoDataConfig(out=out, episodes=1, seed=0, resolution=32, robot=request.param,
                            operator="person", progress=False))  # fmt: skip
    return out


def test_the_stand_in_has_the_habits(person: Path) -> None:
    style = STYLES[person.name]["person"]
    assert style.stage_fraction and style.stage_pause_s >= 1.0 and style.close_after_release
    assert style.open_fraction < 1.0


def test_events_are_found_within_five_frames_without_gripper_flags(
    person: Path, tmp_path: Path
) -> None:
    out = tmp_path / "lab"
    summary = annotate(AnnotateConfig(src=person, out=out, registry="tabletop",
                                      subtask_source="events", progress=False))  # fmt: skip
    truth = read_rain_meta(person).subtasks
    got = read_rain_meta(out).subtasks
    assert [(s.episode, s.action_type) for s in got] == [(s.episode, s.action_type)
                                                         for s in truth]  # fmt: skip
    for t, g in zip(truth, got, strict=True):
        if t.action_type in ("grasp", "release"):
            assert abs(g.interaction_frame - t.interaction_frame) <= TOLERANCE, (t, g)
    rng = json.loads((out / "meta/rain/info.json").read_text())["label_params"]["gripper_range"]
    assert rng["source"] == "observed" and "observed" in summary.gripper


def test_the_nominal_range_misses_the_so101_operators_release(
    person: Path, tmp_path: Path
) -> None:
    if person.name != "so101":
        pytest.skip("the Panda's release opens by a fifth of its range either way")
    cfg = AnnotateConfig(src=person, out=tmp_path / "lab", registry="tabletop",
                         subtask_source="events", progress=False,
                         observe_gripper_range=False)  # fmt: skip
    with pytest.raises(DatasetError, match=r"open 100 \.\. closed 0 \(given\).*--gripper-open"):
        annotate(cfg)
