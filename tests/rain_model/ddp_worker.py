"""Entry point of one process of the two-process gloo DDP test (spawned, so importable)."""

from __future__ import annotations

import os
from pathlib import Path

import torch
from safetensors.torch import save_file


def ddp_config():
    """rain-tiny, 3 + 2 steps."""
    from rain_model import get_preset

    train = {
        "stage1_steps": 3,
        "stage2_steps": 2,
        "warmup_steps": 1,
        "log_every": 1,
        "rrs_probability": 0.0,
    }
    return get_preset("rain-tiny").replace(train=train)


def train_rank(rank: int, world: int, port: int, dataset: str, out: str, result_dir: str) -> None:
    """Run ``rain_model.fit`` as rank ``rank`` of ``world`` and save this rank's weights."""
    os.environ.update(
        MASTER_ADDR="127.0.0.1",
        MASTER_PORT=str(port),
        RANK=str(rank),
        WORLD_SIZE=str(world),
        LOCAL_RANK=str(rank),
    )
    torch.set_num_threads(1)
    from rain_model import fit

    result = fit(dataset, ddp_config(), output_dir=out, device="cpu", progress=False)
    state = {k: v.contiguous() for k, v in result.model.state_dict().items()}
    save_file(state, str(Path(result_dir) / f"rank{rank}.safetensors"))
