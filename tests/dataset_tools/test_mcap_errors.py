"""Broken recordings and mismatched mappings: clear errors, and nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap_cases import FRONT, leftovers, mapping, write_mcap

from dataset_tools.bag_synth import SynthBag, SynthCamera, write_bag
from dataset_tools.mcap_import import import_mcap
from rrs.core.errors import ConfigError, DatasetError

SMALL = SynthBag(cameras=(SynthCamera(FRONT, 30.0),), duration_s=0.5)
ONE_CAM = {"front": {"topic": FRONT}}


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("small") / "small.mcap"
    write_bag(path, SMALL)
    return path


def _fails(tmp_path: Path, bags: list[Path], match: str, err: type = DatasetError,
           **overrides: object) -> None:  # fmt: skip
    m = mapping(**{"cameras": ONE_CAM, "ee_pose": None, **overrides})
    out = tmp_path / "out"
    with pytest.raises(err, match=match):
        import_mcap(bags, m, out=out, progress=False)
    assert not out.exists()
    assert leftovers(tmp_path) == []


def test_missing_topic_lists_the_bags_topics(tmp_path: Path, small_bag: Path) -> None:
    _fails(tmp_path, [small_bag], r"topic /top/image \(camera top\) is not in the bag; it has: "
           r"/front/image_raw \(sensor_msgs/Image\), /joint_states \(sensor_msgs/JointState\)",
           cameras={"top": {"topic": "/top/image"}})  # fmt: skip
    _fails(tmp_path, [small_bag], "is sensor_msgs/JointState, expected sensor_msgs/Image",
           cameras={"top": {"topic": "/joint_states"}})  # fmt: skip


def test_joint_names_absent_from_the_messages(tmp_path: Path, small_bag: Path) -> None:
    _fails(tmp_path, [small_bag], r"\['elbow', 'panda_joint1'\] never appear together on "
           r"/joint_states; the messages name: \['panda_finger_joint1', 'panda_joint1'",
           joints={"topic": "/joint_states", "names": ["elbow", "panda_joint1"]})  # fmt: skip


def test_unknown_image_encoding_before_and_during_writing(tmp_path: Path, small_bag: Path
                                                          ) -> None:  # fmt: skip
    bad = tmp_path / "bad" / "yuv.mcap"
    bad.parent.mkdir()
    write_bag(bad, SynthBag(cameras=(SynthCamera(FRONT, 30.0, encoding="yuv422"),),
                            duration_s=0.5))  # fmt: skip
    match = r"/front/image_raw message \d+: unknown image encoding 'yuv422'; supported: rgb8"
    _fails(tmp_path, [bad], match)
    # The second bag fails while the first is already being written: still nothing left.
    _fails(tmp_path, [small_bag, bad], match)


def test_truncated_and_non_mcap_files(tmp_path: Path, small_bag: Path) -> None:
    data = small_bag.read_bytes()
    cut = tmp_path / "bags" / "cut.mcap"
    cut.parent.mkdir()
    cut.write_bytes(data[: len(data) * 2 // 3])
    _fails(tmp_path, [cut], "cut.mcap is truncated: it has no MCAP footer")
    junk = tmp_path / "bags" / "junk.mcap"
    junk.write_bytes(b"not a bag at all, not a bag at all")
    _fails(tmp_path, [junk], "junk.mcap is not an MCAP file")
    _fails(tmp_path, [tmp_path / "bags" / "none.mcap"], "none.mcap does not exist")


def test_unsorted_file(tmp_path: Path, small_bag: Path) -> None:
    from mcap.reader import make_reader

    with small_bag.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        records = list(reader.iter_messages(log_time_order=False))
    js = [i for i, (_, ch, _) in enumerate(records) if ch.topic == "/joint_states"]
    records[js[10]], records[js[11]] = records[js[11]], records[js[10]]
    out = tmp_path / "bags" / "unsorted.mcap"
    out.parent.mkdir()
    write_mcap(out, summary, records)
    _fails(tmp_path, [out], "topic /joint_states is unsorted: message 11 has log time")


def test_reference_camera_slower_than_the_dataset_rate(tmp_path: Path, small_bag: Path) -> None:
    _fails(tmp_path, [small_bag], "runs at 30.0 Hz, slower than fps=60", ConfigError, fps=60)


def test_output_is_refused_when_it_exists(tmp_path: Path, small_bag: Path) -> None:
    (tmp_path / "out").mkdir()
    with pytest.raises(ConfigError, match="already exists"):
        import_mcap([small_bag], mapping(cameras=ONE_CAM, ee_pose=None), out=tmp_path / "out")
