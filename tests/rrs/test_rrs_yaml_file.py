"""The one YAML reader: plain data only, and errors that give the file, line and column."""

from __future__ import annotations

from pathlib import Path

import pytest

from rrs.core.errors import ConfigError
from rrs.core.yaml_file import parse_yaml, read_yaml


def test_a_file_reads_as_plain_data_and_json_reads_too(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text("boxes:\n  - {view: front, box: [1, 2, 3, 4]}\n")
    (tmp_path / "b.json").write_text('{"boxes": [{"view": "front", "box": [1, 2, 3, 4]}]}')
    assert read_yaml(tmp_path / "a.yaml") == read_yaml(tmp_path / "b.json") == {
        "boxes": [{"view": "front", "box": [1, 2, 3, 4]}]}


def test_a_syntax_error_names_file_line_and_column(tmp_path: Path) -> None:
    path = tmp_path / "registry.yaml"
    path.write_text("tasks:\n  - pattern: pick\n    subtasks: [grasp\n  - pattern: x\n")
    with pytest.raises(ConfigError, match=rf"^{path}:4:\d+: not valid YAML: "):
        read_yaml(path)
    with pytest.raises(ConfigError, match=r"^robot file r\.yaml:1:5: not valid YAML"):
        parse_yaml("a: b: c", source="robot file r.yaml")


def test_tags_that_would_build_objects_are_refused() -> None:
    with pytest.raises(ConfigError, match="not valid YAML"):
        parse_yaml("!!python/object/apply:os.system ['true']", source="x.yaml")


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="nope.yaml does not exist"):
        read_yaml(tmp_path / "nope.yaml")
