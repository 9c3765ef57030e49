"""Fixtures: the scene, and a rain-tiny checkpoint trained for a few steps."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def sim():
    from examples.sim import TabletopSim

    with TabletopSim() as s:
        yield s


@pytest.fixture(scope="session")
def checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """rain-tiny (random encoder) after 3 + 2 steps on a small labelled dataset.

    The dataset is the trainer tests' factory (views ``agentview`` and ``wrist``, state 8,
    action 7, the default action-type vocabulary): its contents do not matter here, only
    that the checkpoint's interface is the scene's.
    """
    torch = pytest.importorskip("torch")
    sys.path.insert(0, str(ROOT / "rain_model"))
    from dataset_factory import make_rain_dataset

    from rain_model import get_preset
    from rain_model.trainer import fit

    tmp = tmp_path_factory.mktemp("ckpt")
    data = make_rain_dataset(tmp / "ds", episodes=1, frames_per_subtask=4, with_rrs=False)
    cfg = get_preset("rain-tiny")
    cfg = replace(cfg, train=replace(cfg.train, stage1_steps=3, stage2_steps=2, warmup_steps=2))
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        fit(data, cfg, output_dir=tmp / "run", progress=False)
    finally:
        torch.set_num_threads(threads)
    return tmp / "run"
