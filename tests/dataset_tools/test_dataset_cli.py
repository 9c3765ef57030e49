"""The rrs subcommands: summaries as JSON, errors as exit code 2 with the message."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from mcap_cases import mapping_dict

from dataset_tools.bag_synth import SynthRecord
from dataset_tools.mcap_import import ImportSummary
from rrs.cli import main
from rrs.cli.datasets import parse_episodes, parse_splits
from rrs.core.errors import ConfigError


def test_import_and_info_commands(main_bag: tuple[Path, SynthRecord],
                                  imported: tuple[Path, ImportSummary], tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    cfg = tmp_path / "map.yaml"
    cfg.write_text(yaml.safe_dump(mapping_dict()))
    out, js = tmp_path / "ds", tmp_path / "import.json"
    argv = ["import-mcap", str(main_bag[0]), "--config", str(cfg), "--out", str(out), "--quiet"]
    assert main([*argv, "--json", str(js)]) == 0
    got = json.loads(js.read_text())
    assert (got["frames"], got["dropped"]) == (imported[1].frames, imported[1].dropped)
    assert "imported 1 bag(s)" in capsys.readouterr().out
    assert main(argv) == 2
    assert "already exists; pass --overwrite" in capsys.readouterr().err
    assert main(["info", str(out), "--json", str(tmp_path / "info.json")]) == 0
    info = json.loads((tmp_path / "info.json").read_text())
    assert info["frames"] == imported[1].frames and info["labels"] == ["label.stamp_ns"]
    assert main(["delete-episodes", str(out), "--episodes", "0", "--out", str(tmp_path / "d")]) == 2
    assert "leaves nothing to write" in capsys.readouterr().err


def test_merge_command(imported: tuple[Path, ImportSummary], tmp_path: Path) -> None:
    js = tmp_path / "m.json"
    src = str(imported[0])
    assert main(["merge", src, src, "--out", str(tmp_path / "m"), "--json", str(js)]) == 0
    got = json.loads(js.read_text())
    assert got["outputs"][str(tmp_path / "m")] == {"episodes": 2, "frames": 2 * imported[1].frames}
    assert "meta/rain/info.json.extra.episodes" in got["tables"]


def test_episode_and_split_parsing() -> None:
    assert parse_episodes("0-3, 7,9") == [0, 1, 2, 3, 7, 9]
    assert parse_splits(["train=0.8", "val=0.2"]) == {"train": 0.8, "val": 0.2}
    assert parse_splits(["a=0-2", "b=5"]) == {"a": [0, 1, 2], "b": [5]}
    with pytest.raises(ConfigError, match="expected e.g."):
        parse_episodes("1-x")
    with pytest.raises(ConfigError, match="NAME=FRACTION"):
        parse_splits(["0.5"])
