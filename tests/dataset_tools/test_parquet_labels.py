"""The pyarrow label-column writer: what lerobot's add_features writes, without its copies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.lerobot_io import DatasetWriter, open_dataset
from dataset_tools.parquet_labels import LabelColumnWriter, write_label_columns
from rrs.core.errors import DatasetError

LENGTHS = (5, 7)
FEATURES = {
    "observation.state": {"dtype": "float32", "shape": (3,), "names": None},
    "action": {"dtype": "float32", "shape": (2,), "names": None},
}
LABELS = {
    "label.subtask": {"dtype": "int64", "shape": (1,), "names": None},
    "label.plan": {"dtype": "float32", "shape": (24,), "names": None},
    "label.segmentation.top": {"dtype": "uint8", "shape": (12,), "names": None},
}


@pytest.fixture(scope="module")
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plabels") / "src"
    rng = np.random.default_rng(0)
    with DatasetWriter(out, fps=10, features=FEATURES) as w:
        for n in LENGTHS:
            w.add_episode(
                ({"observation.state": rng.normal(size=3).astype(np.float32),
                  "action": rng.normal(size=2).astype(np.float32)} for _ in range(n)),
                task="reach",
            )  # fmt: skip
    return out


def _columns(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "label.subtask": rng.integers(0, 4, n),
        "label.plan": rng.normal(size=(n, 24)).astype(np.float32),
        "label.segmentation.top": rng.integers(0, 9, (n, 12)).astype(np.uint8),
    }


def _loaded(root: Path) -> dict[str, np.ndarray]:
    hf = open_dataset(root).hf_dataset.with_format("numpy")
    return {k: np.asarray(hf[k]) for k in hf.column_names}


def test_columns_match_lerobot_add_features_and_sources_keep_their_values(
    source: Path, tmp_path: Path
) -> None:
    tools = pytest.importorskip("lerobot.datasets.dataset_tools")
    n = sum(LENGTHS)
    cols = _columns(n, 1)
    write_label_columns(source, tmp_path / "ours", infos=LABELS, columns=cols)
    add = {k: (v if v.ndim == 1 else _objects(v), LABELS[k]) for k, v in cols.items()}
    tools.add_features(open_dataset(source), add, output_dir=tmp_path / "lerobot")
    ours, theirs, src = (_loaded(p) for p in (tmp_path / "ours", tmp_path / "lerobot", source))
    assert sorted(ours) == sorted(theirs)
    for k in theirs:
        assert ours[k].dtype == theirs[k].dtype, k
        np.testing.assert_array_equal(ours[k], theirs[k], err_msg=k)
    for k in src:
        np.testing.assert_array_equal(ours[k], src[k], err_msg=k)
    info = read_lerobot_info(tmp_path / "ours")
    assert info.features["label.plan"].shape == (24,)
    assert (tmp_path / "ours/meta/episodes").is_dir()


def _objects(v: np.ndarray) -> np.ndarray:
    col = np.empty(len(v), dtype=object)
    col[:] = list(v)
    return col


def test_replacing_a_column_keeps_one_copy_with_the_new_values(
    source: Path, tmp_path: Path
) -> None:
    n = sum(LENGTHS)
    write_label_columns(source, tmp_path / "a", infos=LABELS, columns=_columns(n, 1))
    new = _columns(n, 2)
    write_label_columns(tmp_path / "a", tmp_path / "b", infos=LABELS, columns=new)
    got = _loaded(tmp_path / "b")
    assert list(got).count("label.plan") == 1
    np.testing.assert_array_equal(got["label.plan"], new["label.plan"])
    np.testing.assert_array_equal(got["label.subtask"], new["label.subtask"])


def test_a_column_of_the_wrong_length_names_the_feature(source: Path, tmp_path: Path) -> None:
    cols = _columns(sum(LENGTHS) - 1, 1)
    with pytest.raises(DatasetError, match="label.subtask has 11 rows, the dataset 12"):
        write_label_columns(source, tmp_path / "bad", infos=LABELS, columns=cols)


def _tree(root: Path) -> dict[str, bytes]:
    files = sorted(p for p in root.rglob("*") if p.is_file())
    return {str(p.relative_to(root)): p.read_bytes() for p in files}


def test_streamed_blocks_give_the_bytes_of_one_write_and_small_groups_the_same_values(
    source: Path, tmp_path: Path
) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    n = sum(LENGTHS)
    cols = _columns(n, 3)
    write_label_columns(source, tmp_path / "whole", infos=LABELS, columns=cols)
    streamed = LabelColumnWriter(source, tmp_path / "streamed", infos=LABELS)
    for a, b in ((0, 1), (1, 5), (5, n)):  # blocks that do not follow the episodes
        streamed.append({k: v[a:b] for k, v in cols.items()})
    streamed.close()
    assert _tree(tmp_path / "streamed") == _tree(tmp_path / "whole")
    # a 1-byte budget: every data file is written as one row group per row
    write_label_columns(source, tmp_path / "groups", infos=LABELS, columns=cols, group_bytes=1)
    files = sorted((tmp_path / "groups/data").glob("*/*.parquet"))
    groups = [pq.ParquetFile(f).metadata.num_row_groups for f in files]
    assert sum(groups) == n  # one row per group at a 1-byte budget
    whole, small = _loaded(tmp_path / "whole"), _loaded(tmp_path / "groups")
    assert sorted(whole) == sorted(small)
    for k in whole:
        np.testing.assert_array_equal(small[k], whole[k], err_msg=k)


def test_too_few_streamed_rows_name_the_counts(source: Path, tmp_path: Path) -> None:
    writer = LabelColumnWriter(source, tmp_path / "short", infos=LABELS)
    writer.append({k: v[:4] for k, v in _columns(sum(LENGTHS), 1).items()})
    with pytest.raises(DatasetError, match="4 label rows for a dataset of 12"):
        writer.close()


def test_input_checks_in_small_slices_find_the_first_non_finite_value(
    source: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import shutil

    pa, pq = pytest.importorskip("pyarrow"), pytest.importorskip("pyarrow.parquet")
    from dataset_tools import integrity

    bad = tmp_path / "bad"
    shutil.copytree(source, bad)
    path = next((bad / "data").glob("*/*.parquet"))
    table = pq.read_table(path)
    state = np.asarray(table.column("observation.state").combine_chunks().flatten()).reshape(-1, 3)
    state = state.copy()
    state[8, 1] = np.nan  # row 8: episode 1 (5 + 7 frames), frame 3
    state[10, 2] = np.inf
    col = pa.FixedSizeListArray.from_arrays(pa.array(state.reshape(-1)), 3)
    i = table.column_names.index("observation.state")
    pq.write_table(table.set_column(i, table.schema.field(i), col), path)
    monkeypatch.setattr(integrity, "CHECK_ROWS", 3)  # 4 slices of the 12 rows
    found = [p.message for p in integrity.find_problems(bad, videos=False) if p.check == "finite"]
    assert len(found) == 1
    assert "episode 1 frame 3: observation.state[1] is nan (2 non-finite values)" in found[0]
