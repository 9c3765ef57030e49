"""Two CPU processes with the gloo backend train identical DDP replicas."""

from __future__ import annotations

import socket

import pytest
import torch
import torch.multiprocessing as mp
from ddp_worker import ddp_config, train_rank
from safetensors.torch import load_file

from rain_model import fit
from rain_model.checkpoint import load_pretrained
from rain_model.loss_log import read_log
from rain_model.modeling_rain import RainModel


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_two_process_gloo_ddp_keeps_ranks_identical(small_dataset, tmp_path):
    out, res = tmp_path / "run", tmp_path / "ranks"
    res.mkdir()
    mp.spawn(
        train_rank,
        args=(2, _free_port(), str(small_dataset), str(out), str(res)),
        nprocs=2,
        join=True,
    )
    r0, r1 = load_file(str(res / "rank0.safetensors")), load_file(str(res / "rank1.safetensors"))
    assert r0.keys() == r1.keys()
    for k in r0:
        torch.testing.assert_close(r0[k], r1[k], rtol=0, atol=0, msg=k)
    # training moved the weights away from the seeded initialisation of both stages' modules
    _, config = load_pretrained(out)
    torch.manual_seed(config.train.seed)
    init = RainModel(config.model).state_dict()
    for prefix in ("plan_dit.", "tce.", "progress_head."):
        moved = [k for k in r0 if k.startswith(prefix) and not torch.equal(r0[k], init[k])]
        assert moved, prefix
    # the frozen encoder did not move
    assert all(torch.equal(r0[k], init[k]) for k in r0 if k.startswith("encoder."))
    # rank 1 drew other batches: the rank-averaged loss differs from rank 0's alone
    single = fit(
        small_dataset, ddp_config(), output_dir=tmp_path / "single", device="cpu", progress=False
    )
    assert single.steps == 5
    assert read_log(out)[0]["loss"] != read_log(tmp_path / "single")[0]["loss"]
