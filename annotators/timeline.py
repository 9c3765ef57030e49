"""The label timeline of one episode: subtasks, hand state, completion, S_dist, S_align."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import Subtask
from rrs.core._optional import require

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def plot_timeline(
    path: str | Path,
    *,
    subtasks: list[Subtask],
    fps: float,
    series: dict[str, NDArray[Any]],
    title: str = "",
    action_types: list[str] | None = None,
) -> Path:
    """Write the timeline PNG of one episode.

    Args:
        path: Output PNG.
        subtasks: The episode's subtasks (drawn as bands with type and target, interaction
            frames as dashed lines).
        fps: Frame rate, Hz (the x axis is in seconds).
        series: Name -> (T,) values plotted in their own rows (e.g. hand state, completion,
            S_dist, S_align).
        title: Figure title.
        action_types: Vocabulary, to colour subtasks by type.
    """
    matplotlib = require("matplotlib")
    matplotlib.use("Agg")
    plt = require("matplotlib.pyplot")
    n = len(series) + 1
    fig, axes = plt.subplots(n, 1, figsize=(10, 1.3 * n + 0.6), sharex=True)
    types = action_types or sorted({s.action_type for s in subtasks})
    ax = axes[0]
    for s in subtasks:
        c = _COLORS[types.index(s.action_type) % len(_COLORS)] if s.action_type in types else "grey"
        ax.axvspan(s.start / fps, (s.end + 1) / fps, color=c, alpha=0.35)
        ax.text(
            (s.start + s.end + 1) / (2 * fps),
            0.5,
            f"{s.index}: {s.action_type}\n{s.target}",
            ha="center",
            va="center",
            fontsize=8,
        )
    ax.set_yticks([])
    ax.set_ylabel("subtask", rotation=0, ha="right", va="center")
    for ax, (name, values) in zip(axes[1:], series.items(), strict=True):
        v = np.asarray(values, dtype=np.float64).reshape(-1)
        t = np.arange(len(v)) / fps
        if name in ("hand state", "completion"):
            ax.step(t, v, where="post", lw=1.2)
        else:
            ax.plot(t, v, lw=1.2)
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel(name, rotation=0, ha="right", va="center")
        ax.grid(alpha=0.3)
    for ax in axes:
        for s in subtasks:
            ax.axvline(s.interaction_frame / fps, color="k", ls="--", lw=0.7)
    axes[-1].set_xlabel("time (s); dashed: interaction frames")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
