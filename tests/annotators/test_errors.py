"""Bad input gets a clear error naming the file, episode, frame or feature."""

from __future__ import annotations

from pathlib import Path

import pytest
from annotator_cases import Annotated, tiny_dataset

from annotators.annotate import AnnotateConfig, annotate
from annotators.registry import load_registry
from rrs.cli import main
from rrs.core.errors import ConfigError, DatasetError


def _run(src: Path, tmp_path: Path, **kw: object) -> None:
    annotate(AnnotateConfig(src=src, out=tmp_path / "out", progress=False, **kw))  # type: ignore[arg-type]


@pytest.mark.parametrize("missing", ["observation.state", "action"])
def test_missing_state_or_action(tmp_path: Path, missing: str) -> None:
    src = tiny_dataset(
        tmp_path / "src", state=missing != "observation.state", action=missing != "action"
    )
    with pytest.raises(DatasetError, match=f"feature '{missing}' is missing"):
        _run(src, tmp_path)
    assert not (tmp_path / "out").exists()


def test_nan_in_the_state_names_episode_and_frame(tmp_path: Path) -> None:
    src = tiny_dataset(tmp_path / "src", nan_frame=7)
    with pytest.raises(DatasetError, match=r"episode 0 frame 7: observation.state\[1\] is nan"):
        _run(src, tmp_path)


def test_no_gripper_events_and_no_registry(tmp_path: Path) -> None:
    src = tiny_dataset(tmp_path / "src", gripper_events=False)
    with pytest.raises(DatasetError, match="episode 0: no gripper events .* pass --registry"):
        _run(src, tmp_path, robot=_panda_fk())


def _panda_fk() -> object:
    from rrs.core.robots import resolve_robot

    return resolve_robot("panda")


def test_tiny_dataset_without_meta_rain_annotates_from_events(tmp_path: Path) -> None:
    src = tiny_dataset(tmp_path / "src")
    summary = annotate(
        AnnotateConfig(src=src, out=tmp_path / "out", robot=_panda_fk(), progress=False)
    )  # type: ignore[arg-type]
    assert summary.action_types == {"grasp": 1} and summary.unnamed_targets == 1
    assert summary.boundary is None and summary.masks == {
        "front": "no mask: RGB only (no segmentation, no seed boxes)"
    }


def test_registry_naming_unknown_objects(annotated: Annotated, tmp_path: Path) -> None:
    reg = tmp_path / "registry.yaml"
    reg.write_text("tasks:\n  - task: place the {obj} on the {p}\n    subtasks:\n"
                   "      - {action_type: grasp, target: purple_cow}\n")  # fmt: skip
    with pytest.raises(
        ConfigError, match=r"registry.yaml: task .* object 'purple_cow' does not exist"
    ):
        _run(annotated.src, tmp_path, registry=str(reg))
    bad_type = tmp_path / "types.yaml"
    bad_type.write_text(
        "tasks:\n  - task: x\n    subtasks:\n"
        "      - {action_type: grasp, target: drawer, end: never}\n"
    )
    with pytest.raises(ConfigError, match="end='never' is not valid"):
        load_registry(bad_type)
    with pytest.raises(ConfigError, match="neither a file nor a preset"):
        load_registry("no-such-registry")


def test_output_rules_and_cli_exit_code(
    annotated: Annotated, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(ConfigError, match="is the source dataset"):
        AnnotateConfig(src=annotated.src, out=annotated.src)
    with pytest.raises(ConfigError, match="already exists"):
        annotate(AnnotateConfig(src=annotated.src, out=annotated.out, progress=False))
    rc = main(["annotate", str(tmp_path / "nowhere"), "--out", str(tmp_path / "o")])
    assert rc == 2 and "is not a LeRobot dataset" in capsys.readouterr().err
