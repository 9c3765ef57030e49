"""One training stage of ``rain_model.fit``: AdamW, warm-up + cosine, clipping, bf16, DDP.

The batch of global step s comes from ``GroupBatchSampler`` at (seed, s, rank) and the flow
times and noise from a generator seeded by (seed, s, rank), so the stage can start at any step
of a resumed run and take exactly the steps an uninterrupted run would.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import time
from pathlib import Path
from typing import Any

import torch
from torch.nn.parallel import DistributedDataParallel
from torch.utils.data import DataLoader, default_collate
from tqdm import tqdm

from dataset_tools.worker_process import init_worker
from rain_model import loss_log
from rain_model.checkpoint import save_checkpoint
from rain_model.configuration_rain import RainConfig
from rain_model.data import RainDataset
from rain_model.distributed import DistContext
from rain_model.modeling_rain import RainModel
from rain_model.objectives import RainObjective
from rain_model.sampler import GroupBatchSampler


def lr_factor(step: int, warmup: int, total: int) -> float:
    """Linear warm-up over ``warmup`` steps, then cosine decay to 0 at ``total``."""
    if step < warmup:
        return (step + 1) / warmup
    progress = (step - warmup) / max(1, total - warmup)
    return 0.5 * (1.0 + math.cos(math.pi * min(progress, 1.0)))


def run_stage(
    model: RainModel,
    cfg: RainConfig,
    ds: RainDataset,
    ctx: DistContext,
    out: Path,
    *,
    name: str,
    begin: int,
    end: int,
    stop: int,
    step: int,
    params: list[torch.nn.Parameter],
    opt_state: dict[str, Any] | None,
    progress: bool,
) -> tuple[int, dict[str, float]]:
    """Train ``params`` on stage ``name`` from global ``step`` to ``min(end, stop)``.

    Args:
        model: The network (its other parameters stay frozen).
        cfg: The resolved configuration.
        ds: Training samples.
        ctx: This process's place in the run.
        out: Run directory (rank 0 writes the loss log and checkpoints there).
        name: ``"plandit"`` or ``"progress"``.
        begin: First global step of the stage (the schedule starts there).
        end: Global step at which the stage is complete.
        stop: Global step at which to stop early (``max_steps``).
        step: Global step to start from.
        params: The parameters this stage trains.
        opt_state: AdamW state to restore when resuming mid-stage.
        progress: Show a progress bar on rank 0.

    Returns:
        The global step reached and the last logged losses.
    """
    tc = cfg.train
    for p in params:
        p.requires_grad_(True)
    objective = RainObjective(model, tc, name)
    wrapped: torch.nn.Module = objective
    if ctx.world_size > 1:
        ids = [ctx.device.index] if ctx.device.type == "cuda" else None
        wrapped = DistributedDataParallel(objective, device_ids=ids)
    opt = torch.optim.AdamW(params, lr=tc.lr, weight_decay=tc.weight_decay)
    if opt_state is not None:
        opt.load_state_dict(opt_state)
    sampler = GroupBatchSampler(
        ds.subtask_groups(),
        groups_per_batch=tc.groups_per_batch,
        frames_per_group=tc.frames_per_group,
        seed=tc.seed,
        rank=ctx.rank,
        start_step=step,
        num_steps=min(end, stop) - step,
    )
    cuda = ctx.device.type == "cuda"
    loader = DataLoader(
        ds,
        batch_sampler=sampler,
        num_workers=tc.num_workers,
        collate_fn=default_collate,
        pin_memory=cuda,
        worker_init_fn=functools.partial(_init_loader_worker, os.getpid()),
    )
    amp = torch.autocast("cuda", dtype=torch.bfloat16) if cuda and tc.mixed_precision else None
    bar = tqdm(
        total=min(end, stop) - step, desc=f"fit {name}", disable=not (progress and ctx.is_main)
    )
    gen = torch.Generator(device=ctx.device)
    last: dict[str, float] = {}
    t0, n0 = time.perf_counter(), step
    for batch in loader:
        batch = {k: v.to(ctx.device, non_blocking=True) for k, v in batch.items()}
        lr = tc.lr * lr_factor(step - begin, tc.warmup_steps, end - begin)
        for group in opt.param_groups:
            group["lr"] = lr
        gen.manual_seed(tc.seed * 1_000_003 + step * 8191 + ctx.rank)
        with amp or contextlib.nullcontext():
            losses = wrapped(batch, gen)
        losses["loss"].backward()
        grad_norm = torch.nn.utils.clip_grad_norm_(params, tc.grad_clip)
        opt.step()
        opt.zero_grad(set_to_none=True)
        step += 1
        bar.update(1)
        if step % tc.log_every == 0 or step == min(end, stop):
            values = ctx.mean({k: float(v.detach()) for k, v in losses.items()})
            rate = (step - n0) * tc.batch_size * ctx.world_size / (time.perf_counter() - t0)
            last = {**values, "grad_norm": float(grad_norm)}
            if ctx.is_main:
                loss_log.append_log(
                    out, {"step": step, "stage": name, "lr": lr, "samples_per_s": rate, **last}
                )
                bar.set_postfix(loss=f"{values['loss']:.4f}")
        if step % tc.save_every == 0 or step == min(end, stop):
            if ctx.is_main:
                save_checkpoint(
                    model,
                    cfg,
                    out,
                    step=step,
                    keep_last=tc.keep_last,
                    training_state={"step": step, "stage": name, "optimizer": opt.state_dict()},
                )
            ctx.barrier()
    bar.close()
    for p in params:
        p.requires_grad_(False)
    return step, last


def _init_loader_worker(parent_pid: int, worker_id: int) -> None:
    """``worker_init_fn`` of the data-loading processes: they die with the trainer."""
    del worker_id
    init_worker(parent_pid)
