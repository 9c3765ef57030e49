"""``rrs ablate``: does retargeted supervision help? No retarget vs linear vs RRS, end to end.

From one demo dataset it runs the toolkit's own commands, each recorded with its wall time:
``rrs demo-data``, ``rrs annotate`` (the plain label set), ``rrs augment --method linear``
and ``--method rrs`` (retarget label sets on top of it), ``rrs train --preset rain-tiny`` on
each with the same seed and step budget, and one ``rrs eval`` of the three checkpoints on
every split (closed-loop success, open-loop errors). It writes ``ablation.md`` (budget,
commands, table), ``ablation.json`` and ``ablation.png`` into the work directory.
"""

from __future__ import annotations

import functools
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dataset_tools.worker_process import bind_to_parent
from examples.demo_rig import ACTION_SPACES
from rrs.core.errors import ConfigError, RainError, choice_error

VARIANTS: tuple[str, ...] = ("plain", "linear", "rrs")


@dataclass(frozen=True)
class AblationConfig:
    """Options of ``rrs ablate``.

    Attributes:
        out: Work directory (datasets, runs, table).
        episodes: Demo episodes (every perturbed copy counts).
        resolution: Demo image size, pixels.
        seed: Demo, augment and training seed.
        stage1_steps: Training steps of stage 1 per variant.
        stage2_steps: Training steps of stage 2 per variant.
        variants: Which of no retargeting (``plain``), ``linear`` and ``rrs`` to run.
        splits: Evaluation splits (names, ``all``, or split JSON files).
        max_episodes: Only the first N episodes of each split.
        open_loop: Also the open-loop errors.
        resume: Skip steps whose output already exists in ``out``.
        probe: Also the retarget probe.
        closed_loop: Run the rollouts (off: open-loop and probe figures only).
        data: Directory of the demo, plain, linear and rrs datasets (default ``out/data``);
            share one between seeds' runs to vary the training seed only (the datasets are
            made once, by the first run, with its seed).
        groups_per_batch: Subtask groups of 4 frames per batch (None: the preset's, 2).
        action_space: The demonstrations' actions: ``ee_delta`` (LIBERO's) or ``joint``
            (joint-absolute targets, ``rrs demo-data --action-space``).
        image_shift: Random shift of the training images, pixels (``rrs train
            --image-shift``).
        joint_noise: DART perturbation of the demonstrations, rad (``rrs demo-data
            --joint-noise``).
        noisy_copies: Perturbed copies per layout (``rrs demo-data --noisy-copies``).
        cache_frames: Decoded-frame cache of each training (``rrs train --cache-frames``).
    """

    out: str
    episodes: int = 15
    resolution: int = 64
    seed: int = 0
    stage1_steps: int = 300
    stage2_steps: int = 100
    variants: tuple[str, ...] = VARIANTS
    splits: tuple[str, ...] = ("all",)
    max_episodes: int | None = None
    open_loop: bool = True
    resume: bool = False
    probe: bool = True
    closed_loop: bool = True
    data: str | None = None
    groups_per_batch: int | None = None
    action_space: str = "ee_delta"
    image_shift: int = 0
    joint_noise: float = 0.0
    noisy_copies: int = 0
    cache_frames: int | None = None

    def __post_init__(self) -> None:
        if self.action_space not in ACTION_SPACES:
            raise choice_error("action_space", self.action_space, ACTION_SPACES)
        from examples.demo_data import DemoDataConfig  # demo-data's own rules, before any step

        DemoDataConfig(out=Path(self.out), episodes=self.episodes, resolution=self.resolution,
                       action_space=self.action_space, joint_noise=self.joint_noise,
                       noisy_copies=self.noisy_copies)  # fmt: skip
        if self.episodes < 1 or self.stage1_steps < 1 or self.stage2_steps < 1:
            raise ConfigError("episodes, stage1_steps and stage2_steps must be at least 1")
        bad = [v for v in self.variants if v not in VARIANTS]
        if bad or not self.variants:
            raise ConfigError(f"variants {list(self.variants)}: choose from {list(VARIANTS)}")


@dataclass
class AblationSummary:
    """The recorded commands, their wall times and where the results are."""

    out: str
    commands: list[dict[str, Any]] = field(default_factory=list)
    table: str = ""
    seconds: float = 0.0

    def to_text(self) -> str:
        """A one-screen summary: the table and the time per step."""
        lines = [f"rrs ablate: {self.out} ({self.seconds / 60:.1f} min)"]
        for c in self.commands:
            secs = "      ?" if c["seconds"] is None else f"{c['seconds']:7.1f}"
            lines.append(f"  {secs} s  {c['command']}" + ("  (skipped)" if c["skipped"] else ""))
        return "\n".join(lines) + "\n\n" + self.table


# fmt: off
def plan_commands(cfg: AblationConfig) -> list[tuple[str, list[str]]]:
    """``(output path, rrs argv)`` of every step, in order."""
    out, s = Path(cfg.out), str(cfg.seed)
    data, runs = Path(cfg.data) if cfg.data else out / "data", out / "runs"
    demo = ["demo-data", "--out", str(data / "demo"), "--episodes", str(cfg.episodes),
            "--seed", s, "--resolution", str(cfg.resolution), "--quiet",
            *(["--action-space", cfg.action_space] if cfg.action_space != "ee_delta" else []),
            *(["--joint-noise", str(cfg.joint_noise)] if cfg.joint_noise else []),
            *(["--noisy-copies", str(cfg.noisy_copies)] if cfg.noisy_copies else [])]
    cmds = [(str(data / "demo"), demo),
            (str(data / "plain"), ["annotate", str(data / "demo"), "--out", str(data / "plain"),
                                   "--registry", "tabletop", "--quiet"])]
    for m in ("linear", "rrs"):
        if m in cfg.variants:
            cmds.append((str(data / m), ["augment", str(data / "plain"), "--out", str(data / m),
                                         "--method", m, "--seed", s, "--quiet"]))
    for v in cfg.variants:
        cmds.append((str(runs / v / "config.json"), [
            "train", str(data / v), "--preset", "rain-tiny", "--random-encoder",
            "--out", str(runs / v), "--overwrite", "--seed", s,
            "--stage1-steps", str(cfg.stage1_steps), "--stage2-steps", str(cfg.stage2_steps),
            "--num-workers", "0", "--device", "cpu", "--json", str(runs / f"{v}.json"),
            *(["--groups-per-batch", str(cfg.groups_per_batch)] if cfg.groups_per_batch else []),
            *(["--image-shift", str(cfg.image_shift)] if cfg.image_shift else []),
            *(["--cache-frames", str(cfg.cache_frames)] if cfg.cache_frames else [])]))
    ev = ["eval", *(str(runs / v) for v in cfg.variants), "--variants", *cfg.variants,
          "--split", *cfg.splits, "--render-size", str(cfg.resolution), "--quiet",
          "--json", str(out / "eval.json"), "--table", str(out / "eval_table.md"),
          "--plot", str(out / "ablation.png")]
    ev += ["--open-loop"] if cfg.open_loop else []
    ev += ["--probe"] if cfg.probe else []
    ev += [] if cfg.closed_loop else ["--no-closed-loop"]
    ev += ["--max-episodes", str(cfg.max_episodes)] if cfg.max_episodes else []
    cmds.append((str(out / "eval.json"), ev))
    return cmds
# fmt: on


def _run(argv: list[str], log: Path) -> None:
    # one torch thread: on a small shared CPU more threads make rain-tiny 3-5x slower
    env = os.environ | {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
                        "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}  # fmt: skip
    with log.open("a") as fh:
        fh.write(f"\n$ rrs {shlex.join(argv)}\n")
        fh.flush()
        with_us = functools.partial(bind_to_parent, os.getpid())  # a killed ablate ends its step
        proc = subprocess.run([sys.executable, "-m", "rrs.cli", *argv], stdout=fh,
                              stderr=subprocess.STDOUT, env=env, check=False,
                              preexec_fn=with_us)  # fmt: skip
    if proc.returncode != 0:
        raise RainError(f"`rrs {shlex.join(argv)}` failed (exit {proc.returncode}); see {log}")


def _cpu() -> str:
    lines = Path("/proc/cpuinfo").read_text().splitlines()
    names = [ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("model name")]
    return f"{names[0] if names else platform.processor()}, {os.cpu_count()} logical cores"


def _step(argv: list[str], target: str) -> str:
    """Short name of a step: the command and what it produces."""
    path = Path(target)
    return f"{argv[0]} {path.parent.name if path.name == 'config.json' else path.stem}"


def _previous(out: Path) -> dict[str, dict[str, Any]]:
    """Commands recorded by an earlier run in ``out`` (their wall times survive a resume)."""
    path = out / "ablation.json"
    if not path.is_file():
        return {}
    return {c["command"]: c for c in json.loads(path.read_text()).get("commands", [])}


def run_ablation(cfg: AblationConfig) -> AblationSummary:
    """Run (or, with ``resume``, finish) every step and write the report."""
    out = Path(cfg.out)
    for sub in (Path(cfg.data) if cfg.data else out / "data", out / "runs"):
        sub.mkdir(parents=True, exist_ok=True)
    t0, summary, prev = time.perf_counter(), AblationSummary(out=str(out)), _previous(out)
    for target, argv in plan_commands(cfg):
        cmd = "rrs " + shlex.join(argv)
        if cfg.resume and Path(target).exists():
            old = prev.get(cmd, {})
            summary.commands.append({"command": cmd, "step": _step(argv, target),
                                     "seconds": old.get("seconds"), "skipped": True})  # fmt: skip
            continue
        t1 = time.perf_counter()
        _run(argv, out / "commands.log")
        summary.commands.append({"command": cmd, "step": _step(argv, target),
                                 "seconds": time.perf_counter() - t1,
                                 "skipped": False})  # fmt: skip
    summary.seconds = time.perf_counter() - t0
    summary.table = _report(cfg, summary)
    return summary


def _copies(k: int) -> str:
    """How the perturbed demonstrations relate to the layouts (``--noisy-copies k``)."""
    if k == 0:
        return "every episode perturbed"
    return f"each layout clean and {k} perturbed cop{'y' if k == 1 else 'ies'}"


def _report(cfg: AblationConfig, summary: AblationSummary) -> str:
    """Write ``ablation.md`` and ``ablation.json``; returns the Markdown."""
    from examples.evaluation.evaluate import EvalSummary
    from examples.evaluation.probe import probe_markdown
    from examples.evaluation.table import write_table

    out = Path(cfg.out)
    ev = json.loads((out / "eval.json").read_text())
    result = EvalSummary(ev["checkpoints"], ev["splits"], ev["results"], ev["seconds"])
    rows = sorted(result.rows(), key=lambda r: cfg.variants.index(r.variant))
    known = [c["seconds"] for c in summary.commands if c["seconds"] is not None]
    budget = (
        f"Budget: {cfg.episodes} demo episodes at {cfg.resolution} px "
        f"({'datasets of ' + cfg.data if cfg.data else f'seed {cfg.seed}'}); "
        f"rain-tiny (random encoder), {cfg.stage1_steps} + {cfg.stage2_steps} steps per "
        f"variant ({cfg.groups_per_batch or 2} groups of 4 frames a batch), "
        f"{'joint-absolute' if cfg.action_space == 'joint' else 'EE-delta'} actions, "
        f"random shift {cfg.image_shift} px, "
        + (f"DART joint noise {cfg.joint_noise} rad ({_copies(cfg.noisy_copies)}), "
           if cfg.joint_noise else "")
        + f"training seed {cfg.seed}; CPU: {_cpu()}, one torch thread; wall time of the steps "
        f"{sum(known) / 60:.1f} min."
    )
    cmds = "```\n" + "\n".join(c["command"] for c in summary.commands) + "\n```"
    times = "\n".join(
        "| {} | {} |".format(c["step"], "?" if c["seconds"] is None else f"{c['seconds']:.0f}")
        for c in summary.commands
    )
    write_table(
        out / "ablation.md",
        rows,
        result.splits,
        preamble=f"# RRS ablation\n\n{budget}",
        epilogue=f"{probe_markdown(ev['results'])}\n\nCommands:\n\n{cmds}\n\n"
        f"| step | wall time (s) |\n|---|---|\n{times}",
    )
    (out / "ablation.json").write_text(
        json.dumps(
            {
                "config": cfg.__dict__,
                "commands": summary.commands,
                "eval": ev,
                "seconds": summary.seconds,
                "cpu": _cpu(),
            },
            indent=1,
            default=str,
        )
    )
    return (out / "ablation.md").read_text()  # fmt: skip
