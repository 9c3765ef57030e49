"""Command-line options built from the config dataclasses: every field is an option with the
config's own default, or it is said who sets it."""

from __future__ import annotations

import argparse
import dataclasses
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from rrs.cli import build_parser
from rrs.cli.annotate import annotate_options, inspect_options, propose_options
from rrs.cli.augment import augment_options
from rrs.cli.config_options import ConfigOptions, attribute_docs, plain
from rrs.cli.dashboard import act_options, dashboard_options
from rrs.cli.demo_data import demo_data_options
from rrs.cli.evaluate import ablate_options, eval_options
from rrs.cli.train import train_options
from rrs.cli.validate import validate_options

#: Every command whose options come from config dataclasses, with those configs.
COMMAND_CONFIGS: dict[str, Callable[[], Any]] = {
    "augment": augment_options, "annotate": annotate_options, "inspect": inspect_options,
    "demo-data": demo_data_options, "validate": validate_options, "train": train_options,
    "eval": eval_options, "ablate": ablate_options, "propose-boxes": propose_options,
    "dashboard": lambda: (dashboard_options(), act_options(positional=False)),
    "run": lambda: act_options(positional=True),
}  # fmt: skip


def _subparser(command: str) -> argparse.ArgumentParser:
    sub = build_parser()._subparsers._group_actions[0]  # type: ignore[union-attr]
    parser: argparse.ArgumentParser = sub.choices[command]  # type: ignore[attr-defined]
    return parser


def _configs(command: str) -> tuple[ConfigOptions, ...]:
    got = COMMAND_CONFIGS[command]()
    return got if isinstance(got, tuple) else (got,)


@pytest.mark.parametrize("command", sorted(COMMAND_CONFIGS))
def test_every_field_is_one_option_with_the_configs_default_or_is_accounted_for(
    command: str,
) -> None:
    actions = _subparser(command)._actions
    for options in _configs(command):
        for f in dataclasses.fields(options.config):
            where = f"rrs {command}: {options.config.__name__}.{f.name}"
            if f.name in options.exclude:
                assert options.exclude[f.name].strip(), where
                for a in (a for a in actions if a.dest == f.name):  # the option it names
                    assert any(o in options.exclude[f.name] for o in a.option_strings), where
                continue
            mine = [a for a in actions if a.dest == f.name]
            assert len(mine) == 1, f"{where}: {len(mine)} options"
            assert mine[0].help, where
            if f.default is not dataclasses.MISSING:
                default = mine[0].default
                default = tuple(default) if isinstance(default, list) else default
                assert default == f.default, where
            elif f.default_factory is not dataclasses.MISSING:
                assert mine[0].default == f.default_factory(), where


def _build(command: str, argv: list[str], **others: Any) -> list[Any]:
    args = build_parser(command).parse_args([command, *argv])
    return [o.build(args) if not others.get(o.config.__name__) else
            o.build(args, **others[o.config.__name__]) for o in _configs(command)]  # fmt: skip


def test_no_options_give_the_configs_own_defaults(tmp_path: Path) -> None:
    from annotators.annotate import AnnotateConfig
    from annotators.labels import LabelParams
    from annotators.progress import ProgressParams
    from dataset_tools.engine import Engine
    from examples.ablation import AblationConfig
    from examples.demo_data import DemoDataConfig
    from examples.evaluation.configuration_eval import EvalRequest
    from rain_model.request import TrainRequest
    from rrs.augment import AugmentConfig
    from validators.validate import ValidateConfig

    src, out = tmp_path / "src", tmp_path / "out"
    assert _build("augment", [str(src)], AugmentConfig={"shard": None, "limits": None}) == [
        AugmentConfig(src=src)]
    got = _build("annotate", [str(src), "--out", str(out)],
                 AnnotateConfig={"labels": LabelParams()}, LabelParams={"progress":
                                                                       ProgressParams()})
    assert got == [AnnotateConfig(src=src, out=out), LabelParams(), ProgressParams(), Engine()]
    assert _build("demo-data", ["--out", str(out)]) == [DemoDataConfig(out=out), Engine()]
    assert _build("validate", [str(src)]) == [ValidateConfig(dataset=src), Engine()]
    assert _build("train", [str(src), "--out", str(out)]) == [
        TrainRequest(dataset=str(src), output_dir=str(out))]
    assert _build("eval", ["--oracle"]) == [EvalRequest(checkpoints=(), oracle=True)]
    assert _build("ablate", ["--out", str(out)]) == [AblationConfig(out=str(out))]
    from rrs.dashboard.config import ActConfig, DashboardConfig

    assert _build("run", [], ActConfig={}) == [ActConfig()]
    assert _build("dashboard", [], DashboardConfig={"act": None}) == [DashboardConfig(),
                                                                        ActConfig()]


def test_options_reach_their_fields() -> None:
    args = build_parser("augment").parse_args(
        ["augment", "ds", "--method", "linear", "--max-candidates", "2", "--d-max", "0.4",
         "--engine", "ray", "--workers", "3", "--tangent-deg", "20"])  # fmt: skip
    cfg = augment_options().build(args, shard=None, limits=None)
    assert (cfg.method, cfg.max_candidates, cfg.d_max, cfg.engine, cfg.workers,
            cfg.tangent_deg) == ("linear", 2, 0.4, "ray", 3, 20.0)  # fmt: skip
    args = build_parser("eval").parse_args(["eval", "--oracle", "--split", "id", "layout",
                                            "--no-closed-loop"])  # fmt: skip
    req = eval_options().build(args)
    assert req.splits == ("id", "layout") and req.closed_loop is False


def test_docstring_entries_become_the_help() -> None:
    @dataclasses.dataclass
    class Demo:
        """Options.

        Attributes:
            a: First line
                and its continuation (see :mod:`pkg.mod`, ``x``).
            b, c: Shared text.

        Raises:
            Nothing.
        """

        a: int = 1
        b: int = 2
        c: int = 3

    docs = attribute_docs(Demo)
    assert docs == {"a": "First line and its continuation (see :mod:`pkg.mod`, ``x``).",
                    "b": "Shared text.", "c": "Shared text."}  # fmt: skip
    assert plain(docs["a"]) == "First line and its continuation (see mod, x)"


def test_a_command_builds_only_its_own_options() -> None:
    code = ("import sys; from rrs.cli import build_parser; build_parser('info'); "
            "print(sorted(m for m in ('torch', 'mujoco', 'examples.evaluation.evaluate', "
            "'annotators.annotate') if m in sys.modules))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)  # fmt: skip
    assert out.stdout.strip() == "[]"
