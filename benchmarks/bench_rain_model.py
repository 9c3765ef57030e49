"""Training throughput and inference latency of the RAIN network against the control budget.

For ``rain-tiny`` and ``rain-s`` (DINOv2 ViT-S/14 of the real size, random weights, hidden 768,
12 blocks; two 224 x 224 views, state 8, action 7) it measures

- stage-1 training samples/s (TCE + PlanDiT forward, backward, AdamW step) and stage-2
  samples/s (Progress Head only, frozen trunk),
- latency of one policy query (encoder + TCE, 4 Euler flow steps of PlanDiT, Progress Head) at
  batch 1, split into its parts,

and compares the latency with the paper's control budget: the next chunk must be ready before
the 8 executed actions run out, 8 / 20 Hz = 0.4 s.

    python benchmarks/bench_rain_model.py [--device cpu|cuda] [--presets rain-tiny rain-s]
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import time
from dataclasses import replace

import torch

from rain_model import get_preset
from rain_model.modeling_rain import RainModel
from rain_model.objectives import RainObjective

BUDGET_S = 8 / 20.0
VIEWS = ("agentview", "wrist")


def _model(name: str, device: torch.device) -> tuple[RainModel, object]:
    cfg = get_preset(name)
    enc = replace(cfg.model.encoder, pretrained=False, path=None)
    model_cfg = replace(
        cfg.model,
        encoder=enc,
        views=VIEWS,
        action_types=("grasp", "release", "open", "close"),
        state_dim=8,
        action_dim=7,
    )
    torch.manual_seed(0)
    return RainModel(model_cfg).to(device), cfg.replace(model=model_cfg)


def _batch(cfg, b: int, device: torch.device) -> dict[str, torch.Tensor]:
    m, size = cfg.model, cfg.model.encoder.image_size
    return {
        "images": torch.rand(b, len(VIEWS), 3, size, size, device=device),
        "masks": (torch.rand(b, len(VIEWS), size, size, device=device) > 0.8).float(),
        "state": torch.randn(b, m.state_dim, device=device),
        "action_type": torch.randint(0, 4, (b,), device=device),
        "plan": torch.randn(b, m.plan_size, 3, device=device),
        "chunk": torch.randn(b, m.chunk_size, m.action_dim, device=device),
        "chunk_pad": torch.zeros(b, m.chunk_size, device=device),
        "completion": torch.rand(b, device=device).round(),
        "distance": torch.rand(b, device=device),
        "alignment": torch.rand(b, device=device),
        "group_key": torch.arange(b, device=device).div(4, rounding_mode="floor")[:, None],
        "frame_index": torch.arange(b, device=device),
    }


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize()


def _timed(fn, iters: int, device: torch.device) -> list[float]:
    fn()  # warm-up
    out = []
    for _ in range(iters):
        _sync(device)
        t = time.perf_counter()
        fn()
        _sync(device)
        out.append(time.perf_counter() - t)
    return out


def bench_training(model, cfg, stage: str, batch: int, iters: int, device) -> float:
    """Samples per second of one training stage."""
    model.train().requires_grad_(False)
    params = (
        model.trunk_parameters() if stage == "plandit" else list(model.progress_head.parameters())
    )
    for p in params:
        p.requires_grad_(True)
    objective = RainObjective(model, cfg.train, stage)
    opt = torch.optim.AdamW(params, lr=1e-4)
    data = _batch(cfg, batch, device)
    amp = (
        torch.autocast("cuda", dtype=torch.bfloat16)
        if device.type == "cuda"
        else contextlib.nullcontext()
    )

    def step() -> None:
        with amp:
            loss = objective(data)["loss"]
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, 1.0)
        opt.step()
        opt.zero_grad(set_to_none=True)

    times = _timed(step, iters, device)
    model.requires_grad_(False)
    return batch / statistics.median(times)


@torch.no_grad()
def bench_inference(model, cfg, iters: int, device) -> dict[str, float]:
    """(median, min) seconds of one batch-1 policy query and of its parts.

    The minimum is the better estimate on a machine shared with other work.
    """
    model.eval()
    d = _batch(cfg, 1, device)
    amp = (
        torch.autocast("cuda", dtype=torch.bfloat16)
        if device.type == "cuda"
        else contextlib.nullcontext()
    )
    ctx = model.encode(d["images"], d["masks"])
    with amp:
        parts = {
            "encode (DINOv2 + TCE)": _timed(
                lambda: model.encode(d["images"], d["masks"]), iters, device
            ),
            "PlanDiT, 4 flow steps": _timed(
                lambda: model.sample(ctx, d["state"], d["action_type"], steps=4), iters, device
            ),
            "Progress Head": _timed(
                lambda: model.progress(ctx, d["state"], d["action_type"]), iters, device
            ),
            "full query": _timed(
                lambda: model.predict(
                    d["images"], d["masks"], d["state"], d["action_type"], steps=4
                ),
                iters,
                device,
            ),
        }
    return {k: (statistics.median(v), min(v)) for k, v in parts.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--presets", nargs="+", default=["rain-tiny", "rain-s"])
    parser.add_argument("--iters", type=int, default=5)
    parser.add_argument("--skip-training", action="store_true", help="latency only")
    args = parser.parse_args()
    device = torch.device(args.device)
    name = torch.cuda.get_device_name(device) if device.type == "cuda" else "CPU"
    print(f"device {name}, torch {torch.__version__}, threads {torch.get_num_threads()}")
    print(f"control budget: 8 actions at 20 Hz = {BUDGET_S:.2f} s per chunk\n")
    for preset in args.presets:
        model, cfg = _model(preset, device)
        n_train = sum(p.numel() for p in model.trunk_parameters())
        n_head = sum(p.numel() for p in model.progress_head.parameters())
        n_enc = sum(p.numel() for p in model.encoder.parameters())
        batch = 8 if preset == "rain-tiny" or device.type == "cuda" else 4
        if device.type == "cuda" and preset != "rain-tiny":
            batch = 64
        print(
            f"== {preset}: encoder {n_enc / 1e6:.1f} M (frozen), trunk {n_train / 1e6:.1f} M, "
            f"head {n_head / 1e6:.2f} M, image {cfg.model.encoder.image_size}px x 2 views"
        )
        if not args.skip_training:
            s1 = bench_training(model, cfg, "plandit", batch, args.iters, device)
            s2 = bench_training(model, cfg, "progress", batch, args.iters, device)
            print(
                f"  training, batch {batch}: stage 1 {s1:.2f} samples/s, "
                f"stage 2 {s2:.2f} samples/s (median step)"
            )
        lat = bench_inference(model, cfg, args.iters, device)
        for part, (med, best) in lat.items():
            print(f"  {part:<24s} median {1e3 * med:8.1f} ms, min {1e3 * best:8.1f} ms")
        full = lat["full query"][1]
        verdict = "within" if full < BUDGET_S else "OVER"
        print(f"  -> {verdict} the {BUDGET_S:.2f} s budget ({full / BUDGET_S:.0%} of it, min)\n")


if __name__ == "__main__":
    main()
