"""An SO-101 session recorded like ``lerobot-record`` through the whole engine.

``rrs demo-data --robot so101 --like-recording`` (the session fixture ``so101_recording``:
degrees, ``shoulder_pan.pos`` ... ``gripper.pos``, a 0..100 gripper, the leader arm as
``action``, no segmentation, no subtask table) -> ``rrs annotate --robot so101 --boxes
--registry`` (the boxes a user would draw on each episode's first frame) -> ``rrs augment``
-> ``rrs validate --replay`` -> ``rrs train --preset rain-tiny``, every command through
``rrs.cli.main``. The label sets must be joint-absolute, in degrees, under the SO-101
feature names and inside the URDF's joint limits.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from engine_steps import JOINT_CHECKS, annotate_from_boxes, augment, train_rain_tiny, urdf_limits

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import open_dataset
from dataset_tools.rain_meta import read_rain_meta
from rrs.cli import main
from rrs.core.robots import PRESETS

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]  # the fixtures render demos

SO101 = PRESETS["so101"]
NAMES = [*SO101.joint_features, SO101.gripper_feature]
REPLAY = 8  # label sets executed in MuJoCo by rrs validate


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("so101_e2e")


@pytest.fixture(scope="module")
def labelled(so101_recording: Path, work: Path) -> Path:
    from examples.sim_boxes import first_frame_boxes

    (work / "boxes.yaml").write_text(yaml.safe_dump({"boxes": first_frame_boxes(so101_recording)}))
    return annotate_from_boxes(so101_recording, work, robot="so101", boxes=work / "boxes.yaml")


@pytest.fixture(scope="module")
def augmented(labelled: Path, work: Path) -> Path:
    return augment(labelled, work)


def test_annotate_finds_the_generators_subtasks_from_boxes_and_registry(
    labelled: Path, so101_dataset: Path, work: Path
) -> None:
    """Same episodes, same seed: the generator's own table is the truth."""
    meta, truth = read_rain_meta(labelled), read_rain_meta(so101_dataset)
    assert meta.action_space.kind == "joint_absolute" and meta.robot == SO101.to_dict()
    for ep in range(2):
        found, want = meta.episode_subtasks(ep), truth.episode_subtasks(ep)
        assert [(s.action_type, s.target) for s in found] == [
            (s.action_type, s.target) for s in want]  # fmt: skip
        for f, t in zip(found, want, strict=True):
            assert abs(f.interaction_frame - t.interaction_frame) <= 2, (ep, f, t)
    assert json.loads((work / "annotate.json").read_text())["unnamed_targets"] == 0


def test_label_sets_are_joint_absolute_degrees_under_the_so101_names(augmented: Path) -> None:
    info = read_lerobot_info(augmented).features
    assert list(info["action"].names) == NAMES and list(info["observation.state"].names) == NAMES
    meta = read_rain_meta(augmented)
    assert meta.action_space.kind == "joint_absolute"
    assert (meta.action_space.gripper_open, meta.action_space.gripper_closed) == (100.0, 0.0)
    table = open_dataset(augmented).hf_dataset.with_format("numpy")
    valid = np.asarray(table["label.rrs.valid"]) > 0.5  # (N, K)
    k = valid.shape[1]
    chunks = np.asarray(table["label.rrs.action_chunk"]).reshape(len(valid), k, -1, len(NAMES))
    sets = chunks[valid]  # (S, H, 6): every stored label set
    assert len(sets) >= 10
    lower, upper = (np.rad2deg(v) for v in urdf_limits(SO101.urdf_path(), SO101.arm_joints))
    arm = sets[..., :5]
    tol = 1e-3  # degrees (float32 storage)
    assert np.all(arm >= lower - tol) and np.all(arm <= upper + tol), (arm.min((0, 1)), lower)
    assert np.abs(arm).max() > 2 * math.pi  # degrees: radians would all lie within +-pi
    assert sets[..., 5].min() >= 0.0 and sets[..., 5].max() <= 100.0  # gripper.pos 0..100
    # retargeted, not the recording's own chunk at the same frame
    own = np.asarray(table["label.action_chunk"]).reshape(len(valid), -1, len(NAMES))
    rows = np.nonzero(valid)[0]
    assert not np.allclose(sets, own[rows], atol=1.0)


def test_validate_passes_and_the_label_sets_replay_in_mujoco(augmented: Path, work: Path) -> None:
    summary = work / "validate.json"
    argv = ["validate", str(augmented), "--replay", str(REPLAY), "--quiet", "--json", str(summary)]
    assert main(argv) == 0
    report = json.loads(summary.read_text())
    by_name = {r["name"]: r for r in report["results"]}
    n_sets = json.loads((work / "augment.json").read_text())["accepted"]
    for name in JOINT_CHECKS:
        assert by_name[name]["status"] == "pass" and by_name[name]["checked"] == n_sets, name
    replay = report["replay"]["method=rrs"]
    assert replay["trials"] == REPLAY and replay["successes"] >= REPLAY - 1, replay


def test_rain_tiny_trains_on_the_so101_label_sets(augmented: Path, work: Path) -> None:
    _, policy = train_rain_tiny(augmented, work / "run")
    assert policy.config.model.views == ("front", "wrist")
    item = open_dataset(augmented)[0]
    obs = {k: item[k].numpy() for k in ("observation.state", "observation.images.front",
                                        "observation.images.wrist")}  # fmt: skip
    out = policy.predict(obs, "grasp", seed=0)
    assert out.chunk.shape == (16, len(NAMES)) and np.all(np.isfinite(out.chunk))
