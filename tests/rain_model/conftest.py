"""Shared fixtures: small labelled LeRobot datasets written once per session."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from dataset_factory import make_rain_dataset  # noqa: E402


@pytest.fixture(autouse=True)
def _one_thread():
    torch = pytest.importorskip("torch")
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="session")
def rain_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two episodes x two subtasks x 8 frames, with retarget slots."""
    return make_rain_dataset(tmp_path_factory.mktemp("rain") / "ds")


@pytest.fixture(scope="session")
def small_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One episode x two subtasks x 4 frames, no retarget labels."""
    root = tmp_path_factory.mktemp("rain_small") / "ds"
    return make_rain_dataset(root, episodes=1, frames_per_subtask=4, with_rrs=False)
