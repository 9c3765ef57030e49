"""``rrs ablate``: does retargeted supervision help? No retarget vs linear vs RRS, end to end.

From one demo dataset it runs the toolkit's own commands, each recorded with its wall time:
``rrs demo-data``, ``rrs annotate`` (the plain label set), ``rrs augment --method linear``
and ``--method rrs`` (retarget label sets on top of it), ``rrs train --preset rain-tiny`` on
each with the same seed and step budget, and one ``rrs eval`` of the three checkpoints on
every split (closed-loop success, open-loop errors). It writes ``ablation.md`` (budget,
commands, table), ``ablation.json`` and ``ablation.png`` into the work directory.
"""

from __future__ import annotations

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

from rrs.errors import ConfigError, RainError

VARIANTS: tuple[str, ...] = ("plain", "linear", "rrs")


@dataclass(frozen=True)
class AblationConfig:
    """Options of ``rrs ablate`` (see ``rrs ablate --help``)."""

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

    def __post_init__(self) -> None:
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
        lines += [f"  {c['seconds']:7.1f} s  {c['command']}" for c in self.commands]
        return "\n".join(lines) + "\n\n" + self.table


# fmt: off
def plan_commands(cfg: AblationConfig) -> list[tuple[str, list[str]]]:
    """``(output path, rrs argv)`` of every step, in order."""
    out, s = Path(cfg.out), str(cfg.seed)
    data, runs = out / "data", out / "runs"
    demo = ["demo-data", "--out", str(data / "demo"), "--episodes", str(cfg.episodes),
            "--seed", s, "--resolution", str(cfg.resolution), "--quiet"]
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
            "--output-dir", str(runs / v), "--overwrite", "--seed", s,
            "--stage1-steps", str(cfg.stage1_steps), "--stage2-steps", str(cfg.stage2_steps),
            "--num-workers", "0", "--device", "cpu", "--json", str(runs / f"{v}.json")]))
    ev = ["eval", *(str(runs / v) for v in cfg.variants), "--variants", *cfg.variants,
          "--split", *cfg.splits, "--render-size", str(cfg.resolution), "--quiet",
          "--json", str(out / "eval.json"), "--table", str(out / "eval_table.md"),
          "--plot", str(out / "ablation.png")]
    ev += ["--open-loop"] if cfg.open_loop else []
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
        proc = subprocess.run([sys.executable, "-m", "rrs.cli", *argv], stdout=fh,
                              stderr=subprocess.STDOUT, env=env, check=False)  # fmt: skip
    if proc.returncode != 0:
        raise RainError(f"`rrs {shlex.join(argv)}` failed (exit {proc.returncode}); see {log}")


def _cpu() -> str:
    lines = Path("/proc/cpuinfo").read_text().splitlines()
    names = [ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("model name")]
    return f"{names[0] if names else platform.processor()}, {os.cpu_count()} logical cores"


def run_ablation(cfg: AblationConfig) -> AblationSummary:
    """Run (or, with ``resume``, finish) every step and write the report."""
    from examples.ablation_train import needs_workaround, train_in_process
    from examples.evaluation.evaluate import EvalSummary
    from examples.evaluation.table import write_table

    out = Path(cfg.out)
    for sub in ("data", "runs"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    t0, summary = time.perf_counter(), AblationSummary(out=str(out))
    for target, argv in plan_commands(cfg):
        skip = cfg.resume and Path(target).exists()
        shim = not skip and argv[0] == "train" and needs_workaround(argv[1])
        t1 = time.perf_counter()
        if shim:  # see examples.ablation_train
            train_in_process(argv)
        elif not skip:
            _run(argv, out / "commands.log")
        secs = 0.0 if skip else time.perf_counter() - t1
        summary.commands.append({"command": "rrs " + shlex.join(argv), "seconds": secs,
                                 "skipped": skip, "in_process_workaround": shim})  # fmt: skip
    ev = json.loads((out / "eval.json").read_text())
    result = EvalSummary(ev["checkpoints"], ev["splits"], ev["results"], ev["seconds"])
    summary.seconds = time.perf_counter() - t0
    budget = (
        f"Budget: {cfg.episodes} demo episodes at {cfg.resolution} px (seed {cfg.seed}); "
        f"rain-tiny (random encoder), {cfg.stage1_steps} + {cfg.stage2_steps} steps per "
        f"variant; CPU: {_cpu()}; wall time {summary.seconds / 60:.1f} min."
    )
    cmds = "```\n" + "\n".join(c["command"] for c in summary.commands) + "\n```"
    times = "\n".join(
        f"- {c['seconds']:.0f} s: `{c['command'].split(' --')[0]}`" for c in summary.commands
    )
    shimmed = [c["command"].split()[2] for c in summary.commands if c["in_process_workaround"]]
    note = (f"\n\nThe train steps of {', '.join(shimmed)} ran in-process with the same options "
            "(examples/ablation_train.py: rain_model.data refuses the demo's 3-channel "
            "segmentation storage)." if shimmed else "")  # fmt: skip
    write_table(
        out / "ablation.md",
        result.rows(),
        result.splits,
        preamble=f"# RRS ablation\n\n{budget}",
        epilogue=f"Commands:\n\n{cmds}\n\nWall time per step:\n\n{times}{note}",
    )
    summary.table = (out / "ablation.md").read_text()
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
    return summary  # fmt: skip
