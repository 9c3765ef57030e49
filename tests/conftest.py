"""Shared fixtures: small datasets built on disk by the tests themselves."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# Offscreen rendering on CPU-only machines (CI has no display and no GPU).
os.environ.setdefault("MUJOCO_GL", "egl")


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
