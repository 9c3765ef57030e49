"""A ROS 2 bag recorded from a MuJoCo demo through the whole engine.

``tests/data/ros2_demo/`` holds a rosbag2 (MCAP storage, written with ``rosbags`` by
``python -m examples.ros2_demo_bag tests/data/ros2_demo --seed 3``): one Panda
``place_two`` demonstration (two objects on two plates, so augment has a later grasp and
a later release to retarget to) as a driver stack records it (``/joint_states`` at
100 Hz, two JPEG cameras at 20 Hz; no segmentation, no simulator state), the ``rrs
import-mcap`` mapping, the box seeds a user draws on the first frame and the
demonstrator's subtask boundaries (``truth.json``). The bag goes through ``rrs
import-mcap``, ``rrs annotate`` (robot preset, the tabletop registry, the seeds), ``rrs
augment``, ``rrs validate`` and ``rrs train --preset rain-tiny`` for a few steps.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from engine_steps import JOINT_CHECKS, annotate_from_boxes, augment, train_rain_tiny, urdf_limits

from dataset_tools.rain_meta import read_rain_meta
from rrs.cli import main
from rrs.core.robots import PRESETS

pytestmark = pytest.mark.slow

DATA = Path(__file__).resolve().parents[1] / "data" / "ros2_demo"
BAG = DATA / "bag" / "bag.mcap"


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("ros2_bag")


@pytest.fixture(scope="module")
def imported(work: Path) -> Path:
    out = work / "imported"
    argv = ["import-mcap", str(BAG), "--config", str(DATA / "mapping.yaml"), "--out", str(out),
            "--quiet", "--json", str(work / "import.json")]  # fmt: skip
    assert main(argv) == 0
    return out


@pytest.fixture(scope="module")
def labelled(imported: Path, work: Path) -> Path:
    return annotate_from_boxes(imported, work, robot="panda", boxes=DATA / "boxes.yaml")


@pytest.fixture(scope="module")
def augmented(labelled: Path, work: Path) -> Path:
    return augment(labelled, work)


def _column(root: Path, name: str) -> np.ndarray:
    files = sorted((root / "data").rglob("*.parquet"))
    return np.concatenate([np.stack(pq.read_table(f, columns=[name])[name].to_pylist())
                           for f in files])  # fmt: skip


def test_the_committed_bag_is_small_and_what_the_script_writes() -> None:
    truth = json.loads((DATA / "truth.json").read_text())
    size = sum(p.stat().st_size for p in (DATA / "bag").iterdir())
    assert size == truth["bag_bytes"] < 2_000_000


def test_import_gives_joint_absolute_frames_on_the_camera_clock(imported: Path, work: Path) -> None:
    truth = json.loads((DATA / "truth.json").read_text())
    summary = json.loads((work / "import.json").read_text())
    assert summary["episodes"] == 1 and summary["frames"] == truth["frames"]
    meta = read_rain_meta(imported)
    assert meta.action_space.kind == "joint_absolute"
    state, action = _column(imported, "observation.state"), _column(imported, "action")
    assert state.shape == (truth["frames"], 8)
    assert np.array_equal(action[:-1], state[1:])  # action k = state of frame k + 1
    assert state[:, 7].min() >= 0.0 and state[:, 7].max() <= 0.0801  # finger width, m


def test_annotate_finds_the_demonstrated_subtasks(labelled: Path) -> None:
    """The registry names the targets; the follower's gripper places the interactions
    within 2 frames of the demonstrator's command frames."""
    truth = json.loads((DATA / "truth.json").read_text())["subtasks"]
    got = read_rain_meta(labelled).episode_subtasks(0)
    assert [(s.action_type, s.target) for s in got] == [
        (t["action_type"], t["target"]) for t in truth]  # fmt: skip
    for s, t in zip(got, truth, strict=True):
        assert abs(s.interaction_frame - t["interaction_frame"]) <= 2, (s, t)
    masks = json.loads((labelled.parent / "annotate.json").read_text())["masks"]
    assert masks, "the seeds give target masks"


#: How far a regenerated bag may be from the committed one: MuJoCo is bit-reproducible on
#: one machine only (docs/determinism.md). Measured between two machines of this kind
#: (the committed bag against one written elsewhere): joint positions 1.6e-6 apart at most,
#: velocities 4.0e-5, 6 of 708 JPEG images differing, by a mean absolute difference of
#: 0.03 levels at most. Each tolerance leaves a margin of 50x or more over that, and stays
#: far below what a real change gives: the images of a camera moved by one pixel differ
#: by 4.1 levels (least) to 7.0 (median).
POSITION_ATOL = 1e-4  # rad (arm) and m (fingers)
VELOCITY_ATOL = 2e-3  # rad/s, m/s
IMAGE_MAD = 0.5  # mean absolute difference of a decoded image, 8-bit levels
BOX_ATOL = 1  # pixels, each corner of a seed box


def _decoded(bag: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message of ``bag``, per topic: (log time ns, decoded ROS 2 message)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list[tuple[int, object]]] = {}
    with bag.open("rb") as f:
        for _, channel, message, ros in make_reader(
            f, decoder_factories=[DecoderFactory()]
        ).iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, ros))
    return out


def _stamp(msg: object) -> tuple[int, int]:
    stamp = msg.header.stamp  # type: ignore[attr-defined]
    return stamp.sec, stamp.nanosec


def _image(msg: object) -> np.ndarray:
    import cv2

    data = np.frombuffer(bytes(msg.data), np.uint8)  # type: ignore[attr-defined]
    return cv2.imdecode(data, cv2.IMREAD_COLOR).astype(np.int16)


def test_the_script_regenerates_the_bag_within_the_stated_tolerance(tmp_path: Path) -> None:
    """The committed bag is what ``examples.ros2_demo_bag`` writes, compared by meaning:
    the same topics, message counts, clocks, subtask table and mapping exactly; joint
    states, images and seed boxes within the tolerances above (never byte for byte)."""
    import yaml

    from examples.ros2_demo_bag import write_demo_bag

    truth = json.loads((DATA / "truth.json").read_text())
    got_truth = write_demo_bag(tmp_path, seed=truth["seed"])
    for key in ("task", "frames", "joint_states", "seed", "subtasks"):
        assert got_truth[key] == truth[key], key
    for name in ("mapping.yaml", "bag/metadata.yaml"):
        assert yaml.safe_load((tmp_path / name).read_text()) == yaml.safe_load(
            (DATA / name).read_text()), name  # fmt: skip
    got_boxes = yaml.safe_load((tmp_path / "boxes.yaml").read_text())["boxes"]
    ref_boxes = yaml.safe_load((DATA / "boxes.yaml").read_text())["boxes"]
    assert [{k: v for k, v in b.items() if k != "box"} for b in got_boxes] == [
        {k: v for k, v in b.items() if k != "box"} for b in ref_boxes]  # fmt: skip
    box_diff = np.abs(np.array([b["box"] for b in got_boxes]) -
                      np.array([b["box"] for b in ref_boxes]))  # fmt: skip
    assert box_diff.max() <= BOX_ATOL

    got, ref = _decoded(tmp_path / "bag" / "bag.mcap"), _decoded(BAG)
    assert sorted(got) == sorted(ref)
    for topic in ref:
        assert [t for t, _ in got[topic]] == [t for t, _ in ref[topic]], topic  # log times
        assert [_stamp(m) for _, m in got[topic]] == [_stamp(m) for _, m in ref[topic]], topic
    joints = [(g, r) for (_, g), (_, r) in zip(got["/joint_states"], ref["/joint_states"],
                                                strict=True)]  # fmt: skip
    assert all(g.name == r.name for g, r in joints)  # type: ignore[attr-defined]
    pos = np.array([np.subtract(g.position, r.position) for g, r in joints])  # type: ignore
    vel = np.array([np.subtract(g.velocity, r.velocity) for g, r in joints])  # type: ignore
    assert np.abs(pos).max() <= POSITION_ATOL and np.abs(vel).max() <= VELOCITY_ATOL
    for topic in (t for t in ref if t != "/joint_states"):
        mad = [np.abs(_image(g) - _image(r)).mean()
               for (_, g), (_, r) in zip(got[topic], ref[topic], strict=True)]  # fmt: skip
        assert max(mad) <= IMAGE_MAD, (topic, int(np.argmax(mad)), max(mad))


def test_augment_writes_joint_label_sets_inside_the_panda_limits(augmented: Path,
                                                                 work: Path) -> None:  # fmt: skip
    """The later grasp and the later release are retargeted to: joint-absolute chunks in
    the bag's units (rad, finger width in m) inside the URDF's joint limits."""
    summary = json.loads((work / "augment.json").read_text())
    assert summary["accepted"] >= 10 and set(summary["accepted_by_action_type"]) == {
        "grasp", "release"}  # fmt: skip
    assert read_rain_meta(augmented).action_space.kind == "joint_absolute"
    valid = _column(augmented, "label.rrs.valid") > 0.5  # (N, K)
    chunks = _column(augmented, "label.rrs.action_chunk").reshape(*valid.shape, 16, 8)
    sets = chunks[valid]
    assert len(sets) == summary["accepted"]
    panda = PRESETS["panda"]
    lower, upper = urdf_limits(panda.urdf_path(), panda.arm_joints)
    assert np.all(sets[..., :7] >= lower - 1e-6) and np.all(sets[..., :7] <= upper + 1e-6)
    assert sets[..., 7].min() >= 0.0 and sets[..., 7].max() <= 0.0801  # finger width, m


def test_validate_passes_every_joint_check(augmented: Path, work: Path) -> None:
    """No simulator state in a bag: every check but the physics replay."""
    summary = work / "validate.json"
    assert main(["validate", str(augmented), "--quiet", "--json", str(summary)]) == 0
    by_name = {r["name"]: r for r in json.loads(summary.read_text())["results"]}
    accepted = json.loads((work / "augment.json").read_text())["accepted"]
    for name in JOINT_CHECKS:
        assert by_name[name]["status"] == "pass" and by_name[name]["checked"] == accepted, name


def test_rain_tiny_trains_on_the_bag(augmented: Path, work: Path) -> None:
    _, policy = train_rain_tiny(augmented, work / "run")
    assert policy.config.model.views == ("agentview", "wrist")
