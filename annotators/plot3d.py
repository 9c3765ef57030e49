"""A 3D plot of the plan for cameras whose calibration is unknown (nothing to project with)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from rrs.core._optional import require


def plot_plan_3d(path: str | Path, *, labels: dict[str, NDArray[Any]], t: int) -> Path:
    """EE path of the episode (grey), EE at ``t`` (black), plan (cyan), interaction point (red)."""
    matplotlib = require("matplotlib")
    matplotlib.use("Agg")
    plt = require("matplotlib.pyplot")
    ee = np.asarray(labels[schema.EE_POSE], dtype=np.float64)[:, :3]
    plan = np.asarray(labels[schema.PLAN][t], dtype=np.float64).reshape(-1, 3)
    fig = plt.figure(figsize=(5, 4.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*ee.T, color="0.7", lw=1, label="EE path")
    ax.plot(*np.vstack([ee[t : t + 1], plan]).T, color="tab:cyan", marker="o", ms=3, label="plan")
    ax.scatter(*plan[-1], color="tab:red", s=40, label="interaction point")
    ax.scatter(*ee[t], color="k", s=20, label="EE")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"frame {t} (base frame)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    out = Path(path)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
