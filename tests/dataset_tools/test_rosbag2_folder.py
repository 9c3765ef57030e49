"""A rosbag2 folder (``metadata.yaml`` + MCAP files split in time) imports as the one file it
was split from; a folder that is not a rosbag2 recording, or a missing path, is named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap_cases import mapping, write_mcap

from dataset_tools.bag_synth import SynthRecord
from dataset_tools.columns import read_columns
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.mcap_import import ImportSummary, import_mcap
from rrs.core.errors import DatasetError


def split_bag(bag: Path, folder: Path, parts: int) -> list[int]:
    """Write ``bag``'s messages into ``parts`` MCAP files split by log time, and the
    ``metadata.yaml`` ``ros2 bag record`` writes beside them; returns the message counts."""
    from mcap.reader import make_reader

    with bag.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        records = list(reader.iter_messages(log_time_order=False))
    times = np.array([m.log_time for _, _, m in records])
    edges = np.quantile(times, np.linspace(0, 1, parts + 1)[1:-1]).astype(np.int64)
    part = np.searchsorted(edges, times, side="right")
    folder.mkdir(parents=True)
    names, counts = [f"{folder.name}_{i}.mcap" for i in range(parts)], []
    for i, name in enumerate(names):
        mine = [r for r, p in zip(records, part, strict=True) if p == i]
        write_mcap(folder / name, summary, mine)
        counts.append(len(mine))
    info = {"rosbag2_bagfile_information": {
        "version": 9, "storage_identifier": "mcap", "relative_file_paths": names,
        "message_count": len(records),
        "files": [{"path": n, "message_count": c} for n, c in zip(names, counts, strict=True)],
    }}  # fmt: skip
    (folder / "metadata.yaml").write_text(yaml.safe_dump(info))
    return counts


def test_a_split_rosbag2_folder_imports_as_the_file_it_was_split_from(
    main_bag: tuple[Path, SynthRecord], imported: tuple[Path, ImportSummary], tmp_path: Path
) -> None:
    folder = tmp_path / "rosbag2_2026_12_23-10_00_00"
    counts = split_bag(main_bag[0], folder, parts=2)
    assert len(counts) == 2 and min(counts) > 100  # both files hold a part of every topic
    summary = import_mcap([folder], mapping(), out=tmp_path / "ds", progress=False)
    whole_dir, whole = imported
    assert (summary.episodes, summary.frames) == (whole.episodes, whole.frames)
    info = read_lerobot_info(tmp_path / "ds")
    numeric = [k for k, f in info.features.items() if not f.is_media]
    got, want = read_columns(tmp_path / "ds", numeric, []), read_columns(whole_dir, numeric, [])
    for k in numeric:
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)


def test_what_is_not_a_recording_is_named(main_bag: tuple[Path, SynthRecord],
                                          tmp_path: Path) -> None:  # fmt: skip
    def fails(path: Path, match: str) -> None:
        with pytest.raises(DatasetError, match=match):
            import_mcap([path], mapping(), out=tmp_path / "out", progress=False)
        assert not (tmp_path / "out").exists()

    fails(tmp_path / "nowhere", "bag .*nowhere does not exist")
    loose = tmp_path / "loose"
    loose.mkdir()
    (loose / "a.mcap").write_bytes(main_bag[0].read_bytes())
    fails(loose, r"bag folder .*loose has no metadata.yaml.*it holds a\.mcap: pass those files")
    (loose / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": {
        "storage_identifier": "sqlite3", "relative_file_paths": ["a.db3"]}}))  # fmt: skip
    fails(loose, r"stored as 'sqlite3'.*ros2 bag convert")
    (loose / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": {
        "storage_identifier": "mcap", "relative_file_paths": ["a.mcap", "b.mcap"]}}))  # fmt: skip
    fails(loose, r"lists b\.mcap, which .*loose does not hold")
