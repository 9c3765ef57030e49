"""Shared fixtures: small datasets built on disk by the tests themselves; the slow tier.

Two tiers (``make test-fast`` runs ``-m "not slow"``, ``make test`` both): a test is *slow*
when it renders, trains, spawns processes or runs a CLI pipeline. Tests that say so with
``@pytest.mark.slow``; and every test that uses one of :data:`SLOW_FIXTURES` (directly or
through another fixture) is marked here, since those fixtures render or train once per
session: a new test on the demo datasets lands in the slow tier by itself.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# Offscreen rendering on CPU-only machines (CI has no display and no GPU).
os.environ.setdefault("MUJOCO_GL", "egl")

#: Session fixtures that render MuJoCo scenes or train a model: their users are slow.
SLOW_FIXTURES = frozenset({"demo_dataset", "checkpoint", "panda_joint_dataset",
                           "panda_joint_recording", "so101_dataset", "so101_recording"})


#: Where ``make test`` runs tests in 2 processes (``pytest -n 2 --dist loadgroup``), the
#: tests of one family of session fixtures run in one process, so each family is built once;
#: every other test runs beside the rest of its module (module fixtures are built once too).
FIXTURE_FAMILIES = {"demo_dataset": "demo", "checkpoint": "checkpoint",
                    "panda_joint_dataset": "panda_joint", "panda_joint_recording": "panda_joint",
                    "so101_dataset": "so101", "so101_recording": "so101"}  # fmt: skip


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark ``slow`` every test that uses a fixture of :data:`SLOW_FIXTURES`, and put each
    test in its ``xdist_group``: its fixture family, or else its module."""
    for item in items:
        used = set(getattr(item, "fixturenames", ()))
        if SLOW_FIXTURES & used:
            item.add_marker(pytest.mark.slow)
        family = next((f for name, f in FIXTURE_FAMILIES.items() if name in used), None)
        item.add_marker(pytest.mark.xdist_group(family or item.nodeid.split("::")[0]))


@pytest.fixture(scope="session")
def demo_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three scripted episodes (one per task family) at 64 px, seed 0."""
    from examples.demo_data import DemoDataConfig, generate

    out = tmp_path_factory.mktemp("demo") / "demo"
    generate(DemoDataConfig(out=out, episodes=3, seed=0, resolution=64, progress=False))
    return out


@pytest.fixture(scope="session")
def labelled(demo_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The demo dataset annotated with the tabletop registry."""
    from annotators.annotate import AnnotateConfig, annotate

    out = tmp_path_factory.mktemp("labelled") / "demo_labelled"
    annotate(AnnotateConfig(src=demo_dataset, out=out, registry="tabletop", progress=False))
    return out


@pytest.fixture(scope="session")
def augmented(labelled: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``labelled`` augmented with RRS label sets (K = 4, seed 0, one worker)."""
    from rrs.augment import AugmentConfig, augment

    out = tmp_path_factory.mktemp("augmented") / "demo_rrs"
    augment(AugmentConfig(src=labelled, out=out, progress=False))
    return out


@pytest.fixture(scope="session")
def panda_joint_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three Panda episodes (one per family) with joint-absolute actions, 64 px, seed 0."""
    from examples.demo_data import DemoDataConfig, generate

    out = tmp_path_factory.mktemp("panda_joint") / "panda_joint"
    generate(DemoDataConfig(out=out, episodes=3, seed=0, resolution=64, progress=False,
                            action_space="joint"))  # fmt: skip
    return out


@pytest.fixture(scope="session")
def panda_joint_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The first two episodes of ``panda_joint_dataset`` written like a real recording
    (``rrs demo-data --action-space joint --like-recording``): no segmentation, no subtask
    table; ``label.sim_state`` and the scene kept."""
    from rrs.cli import main

    out = tmp_path_factory.mktemp("panda_joint_rec") / "panda_joint_rec"
    code = main(["demo-data", "--out", str(out), "--episodes", "2", "--seed", "0",
                 "--resolution", "64", "--action-space", "joint", "--like-recording",
                 "--quiet"])  # fmt: skip
    if code != 0:
        raise RuntimeError(f"rrs demo-data exited {code}")
    return out


def _demo_cli(out: Path, *args: str) -> Path:
    from rrs.cli import main

    code = main(["demo-data", "--out", str(out), "--seed", "0", "--resolution", "64",
                 "--quiet", "--json", str(out.parent / "summary.json"), *args])  # fmt: skip
    if code != 0:
        raise RuntimeError(f"rrs demo-data {' '.join(args)} exited {code}")
    return out


@pytest.fixture(scope="session")
def so101_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``rrs demo-data --robot so101``: two SO-101 episodes (place_one, place_two), 64 px,
    seed 0, with segmentation and the subtask table; the CLI summary is beside it."""
    return _demo_cli(tmp_path_factory.mktemp("so101") / "so101", "--robot", "so101",
                     "--episodes", "2")  # fmt: skip


@pytest.fixture(scope="session")
def so101_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The same SO-101 episodes written like a ``lerobot-record`` session
    (``--like-recording``: no segmentation, no subtask table; sim_state and scene kept)."""
    return _demo_cli(tmp_path_factory.mktemp("so101_rec") / "so101_rec", "--robot", "so101",
                     "--episodes", "2", "--like-recording")  # fmt: skip
