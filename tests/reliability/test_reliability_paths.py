"""No command ever writes into, over, or around its inputs.

For every command that writes and every bad output path (the input itself, a folder
inside it, its parent with ``--overwrite``, a symlink to it, a folder that is not ours,
a file, ``--json`` into the input) the command exits 2 naming both paths, and a hash of
every file under the sandbox of inputs (and of the decoy folder) is the same before and
after.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from reliability_cases import tree_hash

from dataset_tools.output_paths import MARKER
from rrs.cli import main

pytestmark = pytest.mark.slow

Argv = Callable[[Path, Path], list[str]]
#: Command -> (input under sandbox/inputs, argv for (input, output)).
WRITERS: dict[str, tuple[str, Argv]] = {
    "annotate": (
        "demo",
        lambda i, o: ["annotate", str(i), "--out", str(o), "--registry", "tabletop", "--quiet"],
    ),
    "augment": ("labelled", lambda i, o: ["augment", str(i), "--out", str(o), "--quiet"]),
    "merge": ("demo", lambda i, o: ["merge", str(i), str(i), "--out", str(o)]),
    "split": ("demo", lambda i, o: ["split", str(i), "a=0", "b=1", "--out", str(o)]),
    "delete-episodes": (
        "demo",
        lambda i, o: ["delete-episodes", str(i), "--episodes", "0", "--out", str(o)],
    ),
    "train": ("labelled", lambda i, o: ["train", str(i), "--out", str(o), "--random-encoder"]),
    "inspect": ("labelled", lambda i, o: ["inspect", str(i), "--episode", "0", "--out", str(o)]),
    "inspect-rrs": ("augmented", lambda i, o: ["inspect-rrs", str(i), "--out", str(o)]),
    "reattach": (
        "demo",
        lambda i, o: ["reattach", str(i), "--source", str(i), "--out", str(o)],
    ),
    "import-mcap": (
        "bags/run.mcap",
        lambda i, o: [
            "import-mcap",
            str(i),
            "--config",
            str(i.parent / "mapping.yaml"),
            "--out",
            str(o),
            "--quiet",
        ],
    ),
}
#: Case -> (how the output is chosen from the input, extra flags, words of the message).
CASES: dict[str, tuple[Callable[[Path, Path], Path], list[str], str]] = {
    "same": (lambda i, s: i, ["--overwrite"], "is the input"),
    "inside": (lambda i, s: i / "sub", [], "is inside the input"),
    "inside_meta": (lambda i, s: i / "meta" / "out", ["--overwrite"], "is inside the input"),
    "parent": (lambda i, s: i.parent, ["--overwrite"], "contains the input"),
    "grandparent": (lambda i, s: i.parent.parent, ["--overwrite"], "contains the input"),
    "symlink": (lambda i, s: _link(s / "link", i), ["--overwrite"], "is the input"),
    "not_ours": (lambda i, s: _decoy(s), ["--overwrite"], "not an output of rrs"),
}


def _link(link: Path, target: Path) -> Path:
    link.unlink(missing_ok=True)
    link.symlink_to(target)
    return link


def _decoy(sandbox: Path) -> Path:
    decoy = sandbox / "theirs"
    decoy.mkdir(exist_ok=True)
    (decoy / "notes.txt").write_text("not ours")
    return decoy


def _flags(command: str, flags: list[str]) -> list[str]:
    # inspect and inspect-rrs replace an earlier output of theirs without being asked
    return [f for f in flags if not (command.startswith("inspect") and f == "--overwrite")]


def _check(
    argv: list[str], sandbox: Path, words: str, names: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    before = tree_hash(sandbox)
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert words in err and "Traceback" not in err, err
    for name in names:
        assert name in err, f"{name} not named in: {err}"
    assert tree_hash(sandbox) == before, "a file under the inputs changed or disappeared"


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("command", sorted(WRITERS))
def test_output_never_overlaps_an_input(
    command: str, case: str, sandbox: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rel, argv = WRITERS[command]
    inp = sandbox / "inputs" / rel
    where, flags, words = CASES[case]
    out = where(inp, sandbox)
    names = [] if case == "not_ours" else [str(inp.name)]
    _check(argv(inp, out) + _flags(command, flags), sandbox, words, [*names, out.name], capsys)
    if case == "not_ours":
        assert (out / "notes.txt").read_text() == "not ours" and not (out / MARKER).exists()


@pytest.mark.parametrize("command", ["validate", "info", "annotate", "augment"])
def test_json_summary_never_lands_in_an_input(
    command: str, sandbox: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rel = {"validate": "augmented", "info": "demo", "annotate": "demo", "augment": "labelled"}
    inp = sandbox / "inputs" / rel[command]
    argv = {
        "validate": ["validate", str(inp)],
        "info": ["info", str(inp)],
        "annotate": WRITERS["annotate"][1](inp, tmp_path / "o"),
        "augment": WRITERS["augment"][1](inp, tmp_path / "o"),
    }[command]
    target = inp / "meta" / "info.json"
    _check([*argv, "--json", str(target)], sandbox, "is inside the input", [str(inp)], capsys)


def test_demo_data_and_train_refuse_to_replace_what_is_not_theirs(
    sandbox: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    decoy = _decoy(sandbox)
    argv = ["demo-data", "--out", str(decoy), "--episodes", "1", "--overwrite", "--quiet"]
    _check(argv, sandbox, "not an output of rrs", [str(decoy)], capsys)
    file_out = sandbox / "a-file"
    file_out.write_text("x")
    for argv in (
        ["demo-data", "--out", str(file_out), "--overwrite", "--quiet"],
        ["train", str(sandbox / "inputs" / "labelled"), "--out", str(file_out), "--overwrite"],
    ):
        _check(argv, sandbox, "file", [str(file_out)], capsys)


def test_lerobot_ignores_the_marker(sandbox: Path, tmp_path: Path) -> None:
    """LeRobotDataset loads a marked output and lerobot's own edit tools work on it."""
    from lerobot.datasets.dataset_tools import delete_episodes

    from dataset_tools.lerobot_io import open_dataset

    src = sandbox / "inputs" / "demo"
    assert (src / MARKER).is_file()
    ds = open_dataset(src)
    assert len(ds) == ds.meta.total_frames and ds[0]["observation.state"].shape[0] > 0
    out = tmp_path / "lerobot_out"
    delete_episodes(ds, [0], output_dir=out, repo_id="local/lerobot_out")
    again = open_dataset(out)
    assert again.meta.total_episodes == ds.meta.total_episodes - 1
