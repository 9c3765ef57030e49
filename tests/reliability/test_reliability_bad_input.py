"""Bad input fails loudly: every damaged dataset, through every command that loads it,
ends with exit code 2 and one message naming the file / episode / frame, no traceback,
no output folder and no temporary sibling left behind, and the input unchanged.

Parametrised over the corruptions of :mod:`corrupt` and the commands (in-process
``rrs.cli.main``); 100+ cases on copies of the shared 64 px demo datasets.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
import reliability_cases as corrupt
from reliability_cases import tree_hash

from rrs.cli import main

pytestmark = pytest.mark.slow

#: Command -> argv for (dataset, output folder, a second sound dataset).
RAW_COMMANDS: dict[str, Callable[[Path, Path, Path], list[str]]] = {
    "annotate": lambda d, o, g: [
        "annotate",
        str(d),
        "--out",
        str(o),
        "--registry",
        "tabletop",
        "--quiet",
    ],
    "validate": lambda d, o, g: ["validate", str(d)],
    "delete-episodes": lambda d, o, g: [
        "delete-episodes",
        str(d),
        "--episodes",
        "0",
        "--out",
        str(o),
    ],
    "split": lambda d, o, g: ["split", str(d), "a=0", "b=1", "--out", str(o)],
    "merge": lambda d, o, g: ["merge", str(g), str(d), "--out", str(o)],
}
LABELLED_COMMANDS: dict[str, Callable[[Path, Path, Path], list[str]]] = {
    "augment": lambda d, o, g: ["augment", str(d), "--out", str(o), "--quiet"],
    "train": lambda d, o, g: [
        "train",
        str(d),
        "--out",
        str(o),
        "--random-encoder",
        "--stage1-steps",
        "1",
        "--stage2-steps",
        "1",
        "--device",
        "cpu",
    ],
    "validate": lambda d, o, g: ["validate", str(d)],
}
#: ``rrs info`` reads no video; ``rrs inspect`` opens the dataset through lerobot.
INFO_CORRUPTIONS = [c for c in corrupt.CORRUPTIONS if "video" not in c]
INSPECT_CORRUPTIONS = [
    "missing_video",
    "truncated_parquet",
    "missing_episodes_table",
    "malformed_info",
]


def _run_bad(
    argv: list[str], data: Path, out: Path, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    before = tree_hash(data)
    code = main(argv)
    cap = capsys.readouterr()
    err = cap.err
    assert code == 2, err
    assert "Traceback" not in err
    assert expected in err + cap.out, err  # rrs validate lists its failed checks on stdout
    assert not out.exists(), "a failed run must not leave an output folder"
    assert not [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]
    assert tree_hash(data) == before, "the input changed"


@pytest.mark.parametrize("command", sorted(RAW_COMMANDS))
@pytest.mark.parametrize("corruption", sorted(corrupt.CORRUPTIONS))
def test_damaged_source(
    command: str,
    corruption: str,
    damaged: Callable[..., tuple[Path, str]],
    demo_dataset: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    data, expected = damaged("demo", corruption)
    out = tmp_path / "out"
    _run_bad(RAW_COMMANDS[command](data, out, demo_dataset), data, out, expected, capsys)


@pytest.mark.parametrize("command", sorted(LABELLED_COMMANDS))
@pytest.mark.parametrize("corruption", sorted(corrupt.LABELLED_CORRUPTIONS))
def test_damaged_labelled(
    command: str,
    corruption: str,
    damaged: Callable[..., tuple[Path, str]],
    labelled: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    data, expected = damaged("labelled", corruption)
    out = tmp_path / "out"
    _run_bad(LABELLED_COMMANDS[command](data, out, labelled), data, out, expected, capsys)


@pytest.mark.parametrize("corruption", INFO_CORRUPTIONS)
def test_info_names_the_problem(
    corruption: str,
    damaged: Callable[..., tuple[Path, str]],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    data, expected = damaged("demo", corruption)
    code = main(["info", str(data)])
    cap = capsys.readouterr()
    assert code == 2 and "Traceback" not in cap.err
    assert expected in cap.out + cap.err


@pytest.mark.parametrize("corruption", INSPECT_CORRUPTIONS)
def test_inspect_names_the_missing_file(
    corruption: str,
    damaged: Callable[..., tuple[Path, str]],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    data, expected = damaged("demo", corruption)
    out = tmp_path / "inspect"
    argv = ["inspect", str(data), "--episode", "0", "--out", str(out), "--no-video"]
    _run_bad(argv, data, out, expected, capsys)
    assert "huggingface" not in expected


def test_malformed_subtask_table(
    damaged: Callable[..., tuple[Path, str]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data, expected = damaged("labelled", "malformed_subtasks")
    out = tmp_path / "out"
    _run_bad(["augment", str(data), "--out", str(out), "--quiet"], data, out, expected, capsys)


def test_failed_runs_leave_no_empty_output_folder(
    labelled: Path, demo_dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "inspect"
    _run_bad(
        ["inspect", str(labelled), "--episode", "99", "--out", str(out)],
        labelled,
        out,
        "episode",
        capsys,
    )
    run = tmp_path / "run"
    _run_bad(
        ["train", str(demo_dataset), "--out", str(run), "--random-encoder"],
        demo_dataset,
        run,
        "missing RAIN label feature",
        capsys,
    )


def test_validate_fails_a_valid_flag_on_an_empty_slot(
    augmented: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    data = tmp_path / "augmented"
    shutil.copytree(augmented, data)
    expected = corrupt.valid_on_empty_slot(data)
    code = main(["validate", str(data)])
    cap = capsys.readouterr()
    assert code == 2 and "Traceback" not in cap.err
    assert expected in cap.out and "[fail] labels.plan_endpoints" in cap.out
