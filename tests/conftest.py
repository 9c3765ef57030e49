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
