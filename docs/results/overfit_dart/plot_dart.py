"""Draw ``dart_paths.png``: TCP paths of layout 0 in a DART demo dataset.

``python plot_dart.py DATASET OUT.png`` on ``rrs demo-data ... --noisy-copies 7`` output:
the clean copy (episode 0) and three perturbed ones (episodes 1-3), and each frame's
distance from the labelled plan (forward kinematics of the state and of the joint action).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from rrs.core.robot import RobotModel

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(root: Path, out: Path) -> None:
    files = sorted((root / "data").rglob("*.parquet"))
    table = pd.concat([pq.read_table(f).to_pandas() for f in files])
    robot = RobotModel.panda()
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for ep in range(4):
        d = table[table.episode_index == ep]
        state = np.stack(d["observation.state"].values).astype(float)
        action = np.stack(d["action"].values).astype(float)
        measured = np.array([robot.fk(q[:7])[0] for q in state])
        planned = np.array([robot.fk(q[:7])[0] for q in action])
        t = np.arange(len(state)) / 20.0
        label = "clean" if ep == 0 else f"perturbed copy {ep}"
        ax[0].plot(measured[:, 0], measured[:, 1], lw=1.2 if ep else 2.5, label=label)
        off = 100 * np.linalg.norm(measured[1:] - planned[:-1], axis=1)
        ax[1].plot(t[1:], off, lw=1, label=label)
    ax[0].set(xlabel="x (m)", ylabel="y (m)", title="measured TCP, layout 0 (place_one)")
    ax[0].axis("equal")
    ax[0].legend(fontsize=8)
    ax[1].set(xlabel="time (s)", ylabel="|TCP(state k+1) - TCP(label k)| (cm)",
              title="distance from the labelled plan")  # fmt: skip
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
