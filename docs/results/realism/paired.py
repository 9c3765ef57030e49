"""Realism of two augment outputs of one source, paired by label set.

    python docs/results/realism/paired.py RRS_DATASET LINEAR_DATASET OUT.json

Runs the realism check (examples.realism) on every label set of both datasets and pairs the
label sets that retarget the same frame to the same target with the same action type. Prints
per action type the mean of each figure over the pairs with the standard error of the paired
difference (rrs - linear).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

from examples.realism import realism

FIGURES = ("mean_m", "max_m", "end_m", "duration_ratio")


def _key(s):
    episode, frame = s.label.split()[1], s.label.split()[3]
    return (episode, frame, s.action_type, s.target)


def main(rrs_root: str, linear_root: str, out: str) -> None:
    runs = {m: realism(root, 10**9) for m, root in (("rrs", rrs_root), ("linear", linear_root))}
    by = {m: {_key(s): s for s in samples if not s.error} for m, samples in runs.items()}
    common = sorted(set(by["rrs"]) & set(by["linear"]))
    rows = {}
    for kind in ("all", "grasp", "release", "close"):
        keys = [k for k in common if kind in ("all", k[2])]
        row = {"pairs": len(keys)}
        for f in FIGURES:
            a = np.array([getattr(by["rrs"][k], f) for k in keys])
            b = np.array([getattr(by["linear"][k], f) for k in keys])
            d = a - b
            row[f] = {"rrs": float(a.mean()), "linear": float(b.mean()), "diff": float(d.mean()),
                      "diff_se": float(d.std(ddof=1) / np.sqrt(len(d))) if len(d) > 1 else 0.0}
        rows[kind] = row
    failed = {m: sum(bool(s.error) for s in samples) for m, samples in runs.items()}
    doc = {"label_sets": {m: len(v) for m, v in runs.items()}, "failed": failed, "paired": rows,
           "samples": {m: [dataclasses.asdict(s) for s in v] for m, v in runs.items()}}
    Path(out).write_text(json.dumps(doc, indent=1) + "\n")
    print(f"label sets: {doc['label_sets']}, demonstrator failed: {failed}, pairs: {len(common)}")
    print("| action type | pairs | figure | rrs | linear | rrs - linear |")
    print("|---|---|---|---|---|---|")
    for kind, row in rows.items():
        for f in FIGURES:
            r, k = row[f], (1 if f == "duration_ratio" else 100)
            name = f.replace("_m", " (cm)")
            print(f"| {kind} | {row['pairs']} | {name} | {k * r['rrs']:.2f} | "
                  f"{k * r['linear']:.2f} | {k * r['diff']:+.2f} ± {k * r['diff_se']:.2f} |")


if __name__ == "__main__":
    main(*sys.argv[1:4])
