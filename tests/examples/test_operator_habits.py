"""Stand-ins recorded with a person's habits at the leader (part-way opening, a staged close
with a pause, a small release opening, the empty gripper closed afterwards), for both arms:
annotate finds every grasp and release within 5 frames of the demonstrator's truth with no
gripper flags, and the robot's nominal range alone misses them on the SO-101."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from annotators.annotate import AnnotateConfig, annotate
from dataset_tools.columns import read_columns
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import read_rain_meta
from examples.demo_data import DemoDataConfig, generate
from examples.scene import FINGER_OPEN
from examples.so101_scene import GRIPPER_OPEN_POS
from rrs.core.errors import DatasetError
from rrs.core.robots import PRESETS

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]  # fixtures render demos
TOLERANCE = 5  # frames
#: How far the scripted demonstrators open the follower (Panda: full width; SO-101: 60).
SCRIPTED_OPEN = {"panda": 2 * FINGER_OPEN, "so101": GRIPPER_OPEN_POS}


@pytest.fixture(scope="module", params=["panda", "so101"])
def person(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("person") / request.param
    generate(DemoDataConfig(out=out, episodes=1, seed=0, resolution=32, robot=request.param,
                            operator="person", progress=False))  # fmt: skip
    return out


def _longest_rest(g: np.ndarray, tol: float) -> tuple[int, float]:
    """(length, mean value) of the longest run of frames changing by at most ``tol``."""
    best, run = (0, 0.0), 0
    for t in range(1, len(g)):
        run = run + 1 if abs(g[t] - g[t - 1]) <= tol else 0
        if run > best[0]:
            best = (run, float(g[t - run : t + 1].mean()))
    return best


def test_the_recorded_follower_shows_the_habits(person: Path) -> None:
    """Read from the dataset: a part-way opening, a rest between the stages of the close,
    the empty gripper closed after the release."""
    spec, info = PRESETS[person.name], read_lerobot_info(person)
    g = read_columns(person, ["observation.state"], [])["observation.state"][:, -1]
    span, fps = spec.gripper_open - spec.gripper_closed, info.fps
    truth = read_rain_meta(person).subtasks
    grasp = next(s.interaction_frame for s in truth if s.action_type == "grasp")
    release = next(s.interaction_frame for s in truth if s.action_type == "release")
    open_rest = g[int(fps) : grasp].max()  # after the first second (the start state)
    assert open_rest < SCRIPTED_OPEN[person.name] - 0.15 * span  # less than the script opens
    length, level = _longest_rest(g[grasp - int(2 * fps) : grasp], tol=0.002 * span)
    assert length >= 0.8 * fps and open_rest - level >= 0.05 * span  # paused mid-close
    assert g[release:].min() <= spec.gripper_closed + 0.05 * span  # closed, nothing held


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
