"""``rain_model.fit``: two-stage training of RAIN on a labelled LeRobot dataset.

Stage 1 trains TCE, the action-type embedding and PlanDiT on lambda_fm L_fm + lambda_cons
L_cons; stage 2 trains the Progress Head alone on Eq. 6 with the trunk frozen. Each stage has
its own AdamW with linear warm-up then cosine decay, gradients are clipped, CUDA runs under
bf16 autocast. Under ``torchrun`` every process trains a DDP replica (gloo on CPU, nccl on
GPU). Batches, flow times and noise are functions of (seed, step, rank), so a run resumed from
a checkpoint takes exactly the steps an uninterrupted run would.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import torch

from dataset_tools.output_paths import check_no_overlap, check_output_path, write_marker
from rain_model import loss_log
from rain_model.checkpoint import (
    list_checkpoints,
    load_pretrained,
    load_training_state,
    save_pretrained,
)
from rain_model.configuration_rain import RainConfig
from rain_model.data import RainDataset
from rain_model.distributed import DistContext, setup
from rain_model.modeling_rain import RainModel
from rain_model.presets import get_preset
from rain_model.train_stage import run_stage
from rrs.core.errors import ConfigError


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
        mask_views=tuple(v for v in ds.views if v in ds.seg_shapes),
        action_types=tuple(ds.meta.action_types),
        state_dim=ds.state_dim,
        action_dim=ds.action_dim,
        action_space=ds.meta.action_space,
    )
    return replace(cfg, model=model)


def _check_output(out: Path, dataset: Any, *, resume: bool, overwrite: bool) -> None:
    """The toolkit's output-path policy, checked before anything is read or written."""
    root = dataset if isinstance(dataset, (str, Path)) else getattr(dataset, "root", None)
    inputs = [Path(root)] if root is not None else []
    check_no_overlap(out, inputs)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"output_dir={str(out)!r} is a file, not a run directory")
    if out.exists() and any(out.iterdir()) and not (resume or overwrite):
        raise ConfigError(
            f"output_dir={str(out)!r} is not empty; pass resume=True to continue "
            "its run or overwrite=True to replace it"
        )
    if overwrite and not resume:
        check_output_path(out, overwrite=True, inputs=inputs)


def _prepare_output(out: Path, ctx: DistContext, *, resume: bool, overwrite: bool) -> None:
    if ctx.is_main:
        if overwrite and not resume:
            shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True, exist_ok=True)
        write_marker(out)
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
    _check_output(out, dataset, resume=resume, overwrite=overwrite)
    ckpts = list_checkpoints(out) if resume and out.is_dir() else []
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
            cache_frames=probe.train.cache_frames,
        )
    )
    cfg = resolve_config(base, ds)
    _prepare_output(out, ctx, resume=resume, overwrite=overwrite)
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
        step, last[name] = run_stage(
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
