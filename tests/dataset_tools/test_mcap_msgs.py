"""Message decoding: image encodings, joint selection, CDR header stamps."""

from __future__ import annotations

import io
from pathlib import Path
from types import SimpleNamespace as NS

import numpy as np
import pytest

from dataset_tools.bag_synth import SynthRecord
from dataset_tools.ros_msgs import cdr_header_stamp_ns, decode_image, joint_positions, stamp_ns
from dataset_tools.ros_schemas import SCHEMA_NAMES, msgdef
from rrs.core.errors import DatasetError

RGB = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)


def _raw(encoding: str, pixels: np.ndarray, pad: int = 0) -> NS:
    h, w = pixels.shape[:2]
    rows = pixels.reshape(h, -1)
    data = np.concatenate([rows, np.zeros((h, pad), np.uint8)], axis=1).tobytes()
    return NS(encoding=encoding, height=h, width=w, step=rows.shape[1] + pad, data=data)


@pytest.mark.parametrize(("encoding", "pixels"), [
    ("rgb8", RGB), ("bgr8", RGB[..., ::-1]), ("8UC3", RGB[..., ::-1]),
    ("rgba8", np.concatenate([RGB, np.full((5, 7, 1), 9, np.uint8)], axis=2)),
    ("bgra8", np.concatenate([RGB[..., ::-1], np.full((5, 7, 1), 9, np.uint8)], axis=2)),
])  # fmt: skip
def test_raw_encodings_give_the_same_rgb(encoding: str, pixels: np.ndarray) -> None:
    for pad in (0, 3):  # rows padded beyond width * channels
        got = decode_image(_raw(encoding, np.ascontiguousarray(pixels), pad), compressed=False,
                           topic="/c", index=0)  # fmt: skip
        np.testing.assert_array_equal(got, RGB)


def test_mono_is_replicated_into_three_channels() -> None:
    grey = RGB[..., :1]
    got = decode_image(_raw("mono8", np.ascontiguousarray(grey)), compressed=False,
                       topic="/c", index=0)  # fmt: skip
    np.testing.assert_array_equal(got, np.repeat(grey, 3, axis=2))


def test_png_is_lossless_and_unknown_encodings_are_named() -> None:
    import cv2

    ok, png = cv2.imencode(".png", RGB[..., ::-1].copy())
    got = decode_image(NS(format="png", data=png.tobytes()), compressed=True, topic="/c",
                       index=0)  # fmt: skip
    np.testing.assert_array_equal(got, RGB)
    with pytest.raises(DatasetError, match=r"/c message 4: unknown image encoding 'yuv422'.*rgb8"):
        decode_image(_raw("yuv422", RGB), compressed=False, topic="/c", index=4)
    with pytest.raises(DatasetError, match="unknown image encoding.*h264.*jpeg"):
        decode_image(NS(format="h264", data=b""), compressed=True, topic="/c", index=0)
    with pytest.raises(DatasetError, match="does not decode"):
        decode_image(NS(format="jpeg", data=b"xx"), compressed=True, topic="/c", index=0)
    with pytest.raises(DatasetError, match="needs 105 bytes"):
        decode_image(NS(**{**_raw("rgb8", RGB).__dict__, "data": b"1"}), compressed=False,
                     topic="/c", index=0)  # fmt: skip


def test_joints_are_selected_by_name_in_mapping_order() -> None:
    msg = NS(name=["b", "gripper", "a"], position=[2.0, 0.04, 1.0])
    np.testing.assert_array_equal(joint_positions(msg, ("a", "b"), topic="/j", index=0), [1, 2])
    assert joint_positions(msg, ("a", "c"), topic="/j", index=0) is None
    with pytest.raises(DatasetError, match="3 joint names but 2 positions"):
        joint_positions(NS(name=["a", "b", "c"], position=[1, 2]), ("a",), topic="/j", index=0)


def test_header_stamp_read_from_cdr_equals_the_decoded_one(
        main_bag: tuple[Path, SynthRecord]) -> None:  # fmt: skip
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path, rec = main_bag
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        n = 0
        for _, ch, msg, dec in reader.iter_decoded_messages(log_time_order=False):
            if hasattr(dec, "header"):
                assert cdr_header_stamp_ns(msg.data, topic=ch.topic, index=0) == stamp_ns(dec)
                n += 1
    assert n == sum(s.size for s in rec.stamps.values())
    # big-endian CDR
    be = bytes([0, 0, 0, 0]) + (7).to_bytes(4, "big") + (5).to_bytes(4, "big")
    assert cdr_header_stamp_ns(be, topic="/t", index=0) == 7 * 10**9 + 5
    with pytest.raises(DatasetError, match="not a CDR"):
        cdr_header_stamp_ns(b"\x00\x07" + bytes(10), topic="/t", index=0)


def test_schemas_round_trip_through_the_ros2_writer() -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from mcap_ros2.writer import Writer

    buf = io.BytesIO()
    w = Writer(buf)
    s = w.register_msgdef(SCHEMA_NAMES["geometry_msgs/PoseStamped"],
                          msgdef("geometry_msgs/PoseStamped"))  # fmt: skip
    pose = {"header": {"stamp": {"sec": 3, "nanosec": 4}, "frame_id": "base"},
            "pose": {"position": {"x": 1.0, "y": 2.0, "z": 3.0},
                     "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}  # fmt: skip
    w.write_message("/p", s, pose, log_time=1)
    w.finish()
    buf.seek(0)
    msgs = list(make_reader(buf, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    dec = msgs[0].decoded_message
    assert msgs[0].schema.name == "geometry_msgs/msg/PoseStamped"
    assert (dec.header.frame_id, dec.pose.position.z, stamp_ns(dec)) == ("base", 3.0, 3 * 10**9 + 4)
