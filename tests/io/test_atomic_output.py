"""atomic_output_dir: complete outputs appear at once, failures leave nothing behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from dataset_tools.lerobot_io import atomic_output_dir
from dataset_tools.output_paths import MARKER, MARKER_TEXT
from rrs.core.errors import ConfigError


def test_success_renames_into_place(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with atomic_output_dir(out) as tmp:
        (tmp / "a.txt").write_text("new")
        assert not out.exists() and tmp.parent == tmp_path
    assert (out / "a.txt").read_text() == "new"
    assert (out / MARKER).read_text() == MARKER_TEXT  # fixed content: outputs byte-identical
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_failure_leaves_the_old_output_untouched(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with atomic_output_dir(out) as tmp:
        (tmp / "a.txt").write_text("old")
    with pytest.raises(RuntimeError), atomic_output_dir(out, overwrite=True) as tmp:
        (tmp / "a.txt").write_text("half")
        raise RuntimeError("interrupted")
    assert (out / "a.txt").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_overwrite_replaces_and_refusal_names_the_flag(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(ConfigError, match="--overwrite"), atomic_output_dir(out):
        pass
    with atomic_output_dir(out, overwrite=True) as tmp:  # an empty folder may be replaced
        (tmp / "b.txt").write_text("b")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "b.txt"]


def test_overwrite_refuses_a_folder_that_is_not_ours(tmp_path: Path) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("years of work")
    with (
        pytest.raises(ConfigError, match=f"not an output of rrs.*{MARKER}"),
        atomic_output_dir(out, overwrite=True),
    ):
        pass
    assert (out / "thesis.tex").read_text() == "years of work"
