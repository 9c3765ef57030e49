"""The loss log (``loss_log.jsonl``, one JSON object per logged step) and its PNG plot."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

LOG_NAME, PLOT_NAME = "loss_log.jsonl", "loss_curves.png"


def read_log(output_dir: str | Path) -> list[dict[str, Any]]:
    """Rows of the loss log, in order; empty if there is none."""
    p = Path(output_dir) / LOG_NAME
    if not p.is_file():
        return []
    return [json.loads(line) for line in p.read_text().splitlines() if line.strip()]


def truncate_log(output_dir: str | Path, step: int) -> None:
    """Drop rows past ``step`` (a resumed run rewrites them)."""
    rows = [r for r in read_log(output_dir) if r["step"] <= step]
    p = Path(output_dir) / LOG_NAME
    if p.is_file():
        p.write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))


def append_log(output_dir: str | Path, row: dict[str, Any]) -> None:
    """Append one row."""
    with open(Path(output_dir) / LOG_NAME, "a") as f:
        f.write(json.dumps(row, sort_keys=True) + "\n")


def plot_log(output_dir: str | Path) -> Path | None:
    """Plot every loss term against the step, one panel per stage; ``None`` if no rows.

    Uses matplotlib's object API with the Agg canvas, so no global backend is changed.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = read_log(output_dir)
    if not rows:
        return None
    stages = list(dict.fromkeys(r["stage"] for r in rows))
    fig = Figure(figsize=(6 * len(stages), 4))
    FigureCanvasAgg(fig)
    skip = {"step", "stage", "lr", "grad_norm", "samples_per_s"}
    for i, stage in enumerate(stages):
        ax = fig.add_subplot(1, len(stages), i + 1)
        sub = [r for r in rows if r["stage"] == stage]
        for key in [k for k in sub[0] if k not in skip]:
            ax.plot([r["step"] for r in sub], [max(r[key], 1e-8) for r in sub], label=key)
        ax.set_yscale("log")
        ax.set_xlabel("step")
        ax.set_title(f"stage: {stage}")
        ax.legend()
    fig.tight_layout()
    out = Path(output_dir) / PLOT_NAME
    fig.savefig(out, dpi=80)
    return out
