"""The output-path policy and temporary siblings (fast: plain folders, no datasets)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from dataset_tools.output_paths import (
    MARKER,
    atomic_output_dir,
    check_output_path,
    host_tag,
    remove_stale_siblings,
    temp_sibling,
)
from rrs.core.errors import ConfigError


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


@pytest.fixture()
def src(tmp_path: Path) -> Path:
    root = tmp_path / "data" / "src"
    (root / "meta").mkdir(parents=True)
    (root / "meta" / "info.json").write_text("{}")
    return root


@pytest.mark.parametrize(
    ("out", "words"),
    [
        ("src", "is the input"),
        ("src/sub", "is inside the input"),
        ("src/meta/x", "is inside the input"),
        (".", "contains the input"),
        ("..", "contains the input"),
    ],
)
def test_overlap_is_refused_naming_both_paths(src: Path, out: str, words: str) -> None:
    target = src.parent / out
    with pytest.raises(ConfigError, match=words) as err:
        check_output_path(target, overwrite=True, inputs=[src])
    assert str(src) in str(err.value) and os.path.abspath(target) in str(err.value)


def test_symlinks_are_resolved(src: Path, tmp_path: Path) -> None:
    link = tmp_path / "link"
    link.symlink_to(src.parent)
    with pytest.raises(ConfigError, match="contains the input"):
        check_output_path(link, overwrite=True, inputs=[src])
    alias = tmp_path / "alias"
    alias.symlink_to(src)
    with pytest.raises(ConfigError, match="is the input"):
        check_output_path(src, overwrite=True, inputs=[alias])
    with pytest.raises(ConfigError, match="is inside the input"):
        check_output_path(alias / "x", overwrite=False, inputs=[src])


def test_overwrite_needs_our_marker_or_an_empty_folder(tmp_path: Path) -> None:
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("keep me")
    with pytest.raises(ConfigError, match=f"not an output of rrs.*{MARKER}"):
        check_output_path(theirs, overwrite=True)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="is a file"):
        check_output_path(tmp_path / "file", overwrite=True)
    ours = tmp_path / "ours"
    with atomic_output_dir(ours) as tmp:
        (tmp / "a").write_text("1")
    assert check_output_path(ours, overwrite=True) == ours
    (tmp_path / "empty").mkdir()
    assert check_output_path(tmp_path / "empty", overwrite=True) == tmp_path / "empty"
    assert (theirs / "notes.txt").read_text() == "keep me"


def test_marker_is_deterministic(tmp_path: Path) -> None:
    texts = []
    for name in ("a", "b"):
        with atomic_output_dir(tmp_path / name) as tmp:
            (tmp / "x").write_text("same")
        texts.append((tmp_path / name / MARKER).read_bytes())
    assert texts[0] == texts[1] and b"rrs" in texts[0]
    assert str(os.getpid()).encode() not in texts[0]


def test_temp_names_carry_host_and_pid(tmp_path: Path) -> None:
    tmp = temp_sibling(tmp_path / "out")
    assert tmp.name == f".out.tmp-{host_tag()}-{os.getpid()}"


def test_stale_siblings_of_dead_processes_are_removed(tmp_path: Path) -> None:
    out, dead = tmp_path / "out", _dead_pid()
    stale = tmp_path / f".out.tmp-{host_tag()}-{dead}"
    spill = tmp_path / f".out.idmaps-{host_tag()}-{dead}"  # DatasetWriter's per-episode maps
    live = tmp_path / f".out.tmp-{host_tag()}-{os.getpid()}-x"  # not our pattern: kept
    mine = tmp_path / f".out.tmp-{host_tag()}-{os.getppid()}"  # a live process: kept
    remote = tmp_path / f".out.tmp-other-host-{dead}"  # another machine: never stale
    for p in (stale, spill, live, mine, remote):
        (p / "data").mkdir(parents=True)
    with atomic_output_dir(out) as tmp:
        (tmp / "x").write_text("1")
    assert not stale.exists() and not spill.exists()
    assert live.exists() and mine.exists() and remote.exists()
    assert (out / "x").read_text() == "1"


def test_a_stale_old_copy_is_restored_when_the_new_output_never_arrived(tmp_path: Path) -> None:
    out, dead = tmp_path / "out", _dead_pid()
    old = tmp_path / f".out.old-{host_tag()}-{dead}"
    old.mkdir()
    (old / "x").write_text("previous")
    assert remove_stale_siblings(out) == [old]
    assert (out / "x").read_text() == "previous" and not old.exists()


def test_unwritable_destination_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="is not a directory"):
        check_output_path(tmp_path / "missing" / "out", overwrite=False)
    (tmp_path / "f").write_text("")
    with pytest.raises(ConfigError, match="is not a directory"):
        check_output_path(tmp_path / "f" / "out", overwrite=False)


def test_single_file_outputs_are_replaced_only_with_overwrite(tmp_path: Path) -> None:
    rrd = tmp_path / "episode.rrd"
    rrd.write_bytes(b"old")
    with pytest.raises(ConfigError, match="--overwrite"):
        check_output_path(rrd, overwrite=False, file=True)
    assert check_output_path(rrd, overwrite=True, file=True) == rrd
    with pytest.raises(ConfigError, match="is a folder, not a file"):
        check_output_path(tmp_path, overwrite=True, file=True)
