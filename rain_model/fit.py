"""``rain_model.fit``: two-stage training of RAIN on a labelled LeRobot dataset.

Stage 1 trains TCE, the action-type embedding and PlanDiT on lambda_fm L_fm + lambda_cons
L_cons; stage 2 trains the Progress Head alone on Eq. 6 with the trunk frozen. Each stage has
its own AdamW with linear warm-up then cosine decay, gradients are clipped, CUDA runs under
bf16 autocast. Under ``torchrun`` every process trains a DDP replica (gloo on CPU, nccl on
GPU). Batches, flow times and noise are functions of (seed, step, rank), so a run resumed from
a checkpoint takes exactly the steps an uninterrupted run would.
"""

from __future__ import annotations

import contextlib
import json
import math
import shutil
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import torch
from torch.nn.parallel import DistributedDataParallel
from torch.utils.data import DataLoader, default_collate
from tqdm import tqdm

from rain_model import loss_log
from rain_model.checkpoint import (
    list_checkpoints,
    load_pretrained,
    load_training_state,
    save_checkpoint,
    save_pretrained,
)
from rain_model.configuration_rain import RainConfig
from rain_model.data import RainDataset
from rain_model.distributed import DistContext, setup
from rain_model.modeling_rain import RainModel
from rain_model.objectives import RainObjective
from rain_model.presets import get_preset
from rain_model.sampler import GroupBatchSampler
from rrs.errors import ConfigError


@dataclass(frozen=True)
class FitResult:
    """What :func:`fit` produced.

    Attributes:
        output_dir: Run directory; a ``RainPolicy.from_pretrained`` directory once finished.
        config: The resolved configuration (dataset-dependent fields filled).
        model: The trained network (eval mode).
        steps: Global steps completed (stage 1 and 2 together).
        finished: Whether both stages ran to their configured length.
        resumed_from: Step of the checkpoint the run resumed from, if any.
        last_losses: The last logged losses of each stage.
    """

    output_dir: Path
    config: RainConfig
    model: RainModel
    steps: int
    finished: bool
    resumed_from: int | None
    last_losses: dict[str, dict[str, float]]


def lr_factor(step: int, warmup: int, total: int) -> float:
    """Linear warm-up over ``warmup`` steps, then cosine decay to 0 at ``total``."""
    if step < warmup:
        return (step + 1) / warmup
    progress = (step - warmup) / max(1, total - warmup)
    return 0.5 * (1.0 + math.cos(math.pi * min(progress, 1.0)))


def resolve_config(config: RainConfig | str | None, ds: RainDataset) -> RainConfig:
    """A preset name or config with the dataset-dependent model fields filled from ``ds``."""
    cfg = get_preset("rain-s") if config is None else config
    cfg = get_preset(cfg) if isinstance(cfg, str) else cfg
    m = cfg.model
    for name, have in (("chunk_size", ds.chunk_size), ("plan_size", ds.plan_size)):
        if getattr(m, name) != have:
            raise ConfigError(
                f"model.{name}={getattr(m, name)} but the dataset's labels hold {have}"
            )
    model = replace(
        m,
        views=ds.views,
        action_types=tuple(ds.meta.action_types),
        state_dim=ds.state_dim,
        action_dim=ds.action_dim,
    )
    return replace(cfg, model=model)


def _prepare_output(out: Path, ctx: DistContext, *, resume: bool, overwrite: bool) -> None:
    if out.exists() and any(out.iterdir()) and not (resume or overwrite):
        raise ConfigError(
            f"output_dir={str(out)!r} is not empty; pass resume=True to continue "
            "its run or overwrite=True to replace it"
        )
    if ctx.is_main:
        if overwrite and not resume:
            shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True, exist_ok=True)
    ctx.barrier()


def fit(
    dataset: Any,
    config: RainConfig | str | None = None,
    *,
    output_dir: str | Path,
    resume: bool = False,
    overwrite: bool = False,
    device: str | None = None,
    max_steps: int | None = None,
    progress: bool = True,
) -> FitResult:
    """Train RAIN on ``dataset`` and write checkpoints, a loss log and its plot to ``output_dir``.

    Args:
        dataset: Root of a labelled LeRobot dataset, an opened ``LeRobotDataset`` or a
            :class:`~rain_model.data.RainDataset`.
        config: A :class:`RainConfig`, a preset name, or ``None`` for ``rain-s``.
        output_dir: Run directory (must be empty unless ``resume`` or ``overwrite``).
        resume: Continue from the newest checkpoint in ``output_dir`` (the model section of the
            saved config wins; training and deployment sections come from ``config``).
        overwrite: Delete a non-empty ``output_dir`` first.
        device: ``"cpu"``, ``"cuda"`` or ``None`` (CUDA when available).
        max_steps: Stop after this many global steps (the schedule is unchanged), e.g. to
            split a run; the run can be resumed.
        progress: Show a progress bar on rank 0.
    """
    ctx = setup(device)
    try:
        return _fit(
            dataset,
            config,
            Path(output_dir),
            ctx,
            resume=resume,
            overwrite=overwrite,
            max_steps=max_steps,
            progress=progress,
        )
    finally:
        ctx.close()


def _fit(
    dataset: Any,
    config: RainConfig | str | None,
    out: Path,
    ctx: DistContext,
    *,
    resume: bool,
    overwrite: bool,
    max_steps: int | None,
    progress: bool,
) -> FitResult:
    _prepare_output(out, ctx, resume=resume, overwrite=overwrite)
    ckpts = list_checkpoints(out) if resume else []
    base = get_preset(config) if isinstance(config, str) else config
    if ckpts:
        saved = RainConfig.from_dict(json.loads((ckpts[-1] / "config.json").read_text()))
        base = saved if base is None else replace(base, model=saved.model)
    probe = base or get_preset("rain-s")
    ds = (
        dataset
        if isinstance(dataset, RainDataset)
        else RainDataset(
            dataset,
            views=probe.model.views or None,
            image_size=probe.model.encoder.image_size,
            rrs_probability=probe.train.rrs_probability,
        )
    )
    cfg = resolve_config(base, ds)
    tc = cfg.train
    state: dict[str, Any] = {}
    if ckpts:
        model = load_pretrained(ckpts[-1])[0]
        state = load_training_state(ckpts[-1])
    else:
        torch.manual_seed(tc.seed)
        model = RainModel.build(cfg.model, ds.norm_stats())
    model.to(ctx.device).train().requires_grad_(False)
    start = int(state.get("step", 0))
    if ctx.is_main:
        loss_log.truncate_log(out, start)
    total = tc.stage1_steps + tc.stage2_steps
    stop = total if max_steps is None else min(total, max_steps)
    stages = (
        ("plandit", 0, tc.stage1_steps, model.trunk_parameters()),
        ("progress", tc.stage1_steps, total, list(model.progress_head.parameters())),
    )
    step, last = start, {}
    for name, begin, end, params in stages:
        if step >= min(end, stop):
            continue
        opt_state = state.get("optimizer") if state.get("stage") == name else None
        step, last[name] = _run_stage(
            model,
            cfg,
            ds,
            ctx,
            out,
            name=name,
            begin=begin,
            end=end,
            stop=stop,
            step=step,
            params=params,
            opt_state=opt_state,
            progress=progress,
        )
    if ctx.is_main:
        if step == total:
            save_pretrained(model, cfg, out)
        loss_log.plot_log(out)
        summary = {
            "steps": step,
            "finished": step == total,
            "last_losses": last,
            "resumed_from": start if ckpts else None,
            "world_size": ctx.world_size,
        }
        (out / "fit_summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True))
    ctx.barrier()
    return FitResult(
        output_dir=out,
        config=cfg,
        model=model.eval(),
        steps=step,
        finished=step == total,
        resumed_from=start if ckpts else None,
        last_losses=last,
    )


def _run_stage(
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
