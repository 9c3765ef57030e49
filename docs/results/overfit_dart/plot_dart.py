"""TCP paths of layout 0 in a DART demo dataset (n4/demo: rrs demo-data ... --noisy-copies 7): the clean copy and three perturbed ones; run from the directory above n4/."""
import numpy as np, pandas as pd, pyarrow.parquet as pq, matplotlib
matplotlib.use("Agg"); import matplotlib.pyplot as plt
from pathlib import Path
from rrs.robot import RobotModel
root = Path("n4/demo")
t = pd.concat([pq.read_table(f).to_pandas() for f in sorted((root / "data").rglob("*.parquet"))])
robot = RobotModel.panda()
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
for ep in range(4):
    d = t[t.episode_index == ep]
    st = np.stack(d["observation.state"].values).astype(float)
    act = np.stack(d["action"].values).astype(float)
    meas = np.array([robot.fk(q[:7])[0] for q in st])
    lab = np.array([robot.fk(q[:7])[0] for q in act])
    tt = np.arange(len(st)) / 20
    lbl = "clean" if ep == 0 else f"perturbed copy {ep}"
    ax[0].plot(meas[:, 0], meas[:, 1], lw=1.2 if ep else 2.5, label=lbl, zorder=3 - (ep > 0))
    ax[1].plot(tt[1:], 100 * np.linalg.norm(meas[1:] - lab[:-1], axis=1), lw=1, label=lbl)
ax[0].set(xlabel="x (m)", ylabel="y (m)", title="measured TCP, layout 0 (place_one)"); ax[0].axis("equal"); ax[0].legend(fontsize=8)
ax[1].set(xlabel="time (s)", ylabel="|TCP(state k+1) - TCP(label k)| (cm)", title="distance from the labelled plan")
fig.tight_layout(); fig.savefig("/work/wt/s18/docs/results/overfit_dart/dart_paths.png", dpi=110)
