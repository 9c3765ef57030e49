"""`rrs demo-data` argument errors: clear messages, exit code 2, nothing written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dataset_tools.lerobot_io import DatasetWriter
from rrs.cli import main


def _run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    code = main(["demo-data", *args, "--quiet"])
    return code, capsys.readouterr().err


def test_negative_episodes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--episodes", "-3")
    assert code == 2 and "episodes=-3" in err
    assert not (tmp_path / "d").exists()


def test_unknown_family_lists_the_choices(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--families", "juggle")
    assert code == 2 and "juggle" in err and "drawer_store" in err


def test_existing_output_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "d"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    code, err = _run(capsys, "--out", str(out), "--episodes", "1")
    assert code == 2 and "--overwrite" in err and str(out) in err
    assert [p.name for p in out.iterdir()] == ["keep.txt"]


def test_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, err = _run(capsys, "--out", str(blocker / "d"), "--episodes", "1")
    assert code == 2 and "not a directory" in err


def test_interrupted_write_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "ds"
    feats = {"observation.state": {"dtype": "float32", "shape": (2,), "names": None}}
    frames = [{"observation.state": np.zeros(2, np.float32)} for _ in range(3)]
    with pytest.raises(KeyboardInterrupt), DatasetWriter(out, fps=20, features=feats) as w:
        w.add_episode(frames, "task")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []
    with DatasetWriter(out, fps=20, features=feats) as w:  # a rerun succeeds
        w.add_episode(frames, "task")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds"]
    assert (out / "meta" / "info.json").is_file()


def test_so101_refuses_ee_delta_and_the_drawer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--robot", "so101",
                     "--action-space", "ee_delta")  # fmt: skip
    assert code == 2 and "joint-absolute" in err and "--action-space joint" in err
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--robot", "so101",
                     "--families", "drawer_store")  # fmt: skip
    assert code == 2 and "drawer_store" in err and "place_two" in err
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--robot", "ur5")
    assert code == 2 and "ur5" in err and "so101" in err
    assert not (tmp_path / "d").exists()


def test_joint_noise_needs_joint_targets_and_copies_need_noise(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--joint-noise", "0.03")
    assert code == 2 and "--action-space joint" in err
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--action-space", "joint",
                     "--noisy-copies", "3")  # fmt: skip
    assert code == 2 and "--joint-noise" in err
    code, err = _run(capsys, "--out", str(tmp_path / "d"), "--action-space", "joint",
                     "--joint-noise", "0.5")  # fmt: skip
    assert code == 2 and "0..0.2 rad" in err
    assert not (tmp_path / "d").exists()
