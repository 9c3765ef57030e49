"""The ladder table from the rungs' ``rrs eval`` JSON files.

    python docs/results/ladder/table.py ladder/eval_a_privileged.json ladder/eval_b_geometry.json \
        ladder/eval_c_tce.json

Per rung and split: closed-loop success (successes / episodes, mean ± standard error of a
Bernoulli mean), the open-loop plan-end error to the true target on held-out layouts, the
retarget probe (plan end to the new target, and how often it ends nearer the new one than
the original), and switch precision / recall per completion filter.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path


def _se(k: int, n: int) -> float:
    p = k / n
    return math.sqrt(p * (1 - p) / n) if n else 0.0


def main(paths: list[str]) -> None:
    print("| rung | split | success | plan-end error (cm) | probe: to new target (cm) "
          "| probe: nearer new | switch P / R (none) | switch P / R (median3) |")
    print("|---|---|---|---|---|---|---|---|")
    for path in paths:
        doc = json.loads(Path(path).read_text())
        for variant, splits in doc["results"].items():
            for split, r in splits.items():
                k, n = r.get("successes", 0), r.get("episodes", 0)
                pr, sw = r.get("probe", {}), r.get("switching", {})
                cells = [variant, Path(split).stem,
                         f"{k}/{n} = {100 * k / n:.0f} ± {100 * _se(k, n):.0f} %" if n else "-",
                         f"{100 * r['interaction_error_m']:.1f}" if "interaction_error_m" in r
                         else "-",
                         f"{100 * pr['new_error_m']:.1f}" if pr else "-",
                         f"{100 * pr['closer_fraction']:.0f} %" if pr else "-"]
                for f in ("none", "median3"):
                    s = sw.get(f)
                    cells.append(f"{s['precision']:.2f} / {s['recall']:.2f}" if s else "-")
                print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
