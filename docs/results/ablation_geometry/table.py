"""The ablation tables from ``rrs eval`` JSON files, pooled over training seeds.

    python docs/results/ablation_geometry/table.py --splits L/splits20 \
        plain:0=L/eval_b_geometry.json plain:0=W/eval_plain_s0_object.json \
        linear:0=W/eval_linear_s0.json rrs:0=W/eval_rrs_s0.json ...

Each argument is ``VARIANT:SEED=FILE``; every split result in FILE counts for that variant
and seed (the variant's name inside the file does not matter). Printed, as Markdown:
closed-loop success per variant and split pooled over seeds (successes / episodes, mean ±
standard error of a Bernoulli mean) with the lift over ``plain``; the open-loop plan-end
error; the retarget probe (overall and per action type where the file has it); and, per
action type of the subtask, how often a subtask the rollout reached was completed.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any


def _se(k: int, n: int) -> float:
    p = k / n if n else 0.0
    return math.sqrt(p * (1 - p) / n) if n else 0.0


def _cell(k: int, n: int) -> str:
    return f"{100 * k / n:.0f} ± {100 * _se(k, n):.0f} ({k}/{n})" if n else "-"


def load(args: list[str]) -> dict[str, dict[str, list[tuple[int, dict[str, Any]]]]]:
    """``results[variant][split] = [(seed, split result), ...]``."""
    out: dict[str, dict[str, list[tuple[int, dict[str, Any]]]]] = defaultdict(
        lambda: defaultdict(list))  # fmt: skip
    for arg in args:
        head, path = arg.split("=", 1)
        variant, seed = head.split(":")
        doc = json.loads(Path(path).read_text())
        for per in doc["results"].values():
            for split, r in per.items():
                out[variant][Path(split).stem].append((int(seed), r))
    return out


def _registries(split_dir: Path, split: str) -> dict[str, list[str]]:
    doc = json.loads((split_dir / f"{split}.json").read_text())
    return {e["id"]: [s["action_type"] for s in e["registry"]] for e in doc["episodes"]}


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--splits", type=Path, required=True, help="the split files' folder")
    p.add_argument("runs", nargs="+", metavar="VARIANT:SEED=FILE")
    a = p.parse_args(argv)
    res = load(a.runs)
    variants = [v for v in ("plain", "linear", "rrs") if v in res] + sorted(
        set(res) - {"plain", "linear", "rrs"})  # fmt: skip
    splits = [s for s in ("id", "object", "layout", "task") if any(s in res[v] for v in res)]
    seeds = {v: sorted({s for sp in res[v].values() for s, _ in sp}) for v in variants}

    def tally(v: str, s: str) -> tuple[int, int]:
        rows = [r for _, r in res[v].get(s, []) if "successes" in r]
        return sum(r["successes"] for r in rows), sum(r["episodes"] for r in rows)

    print("Closed-loop success, % ± standard error (successes/episodes), pooled over seeds:\n")
    print("| variant | seeds | " + " | ".join(splits) + " | all | lift over plain (all) |")
    print("|---|---|" + "---|" * (len(splits) + 2))
    base = [tally("plain", s) for s in splits] if "plain" in res else None
    for v in variants:
        cells = [tally(v, s) for s in splits]
        k, n = sum(c[0] for c in cells), sum(c[1] for c in cells)
        lift = "-"
        if base and v != "plain" and n:
            bk, bn = sum(c[0] for c in base), sum(c[1] for c in base)
            d = 100 * (k / n - bk / bn)
            lift = f"{d:+.0f} ± {100 * math.hypot(_se(k, n), _se(bk, bn)):.0f} points"
        print(f"| {v} | {', '.join(map(str, seeds[v]))} | "
              + " | ".join(_cell(*c) for c in cells) + f" | {_cell(k, n)} | {lift} |")
    print("\nOpen loop, plan end to the true interaction point (cm), mean over seeds:\n")
    print("| variant | " + " | ".join(splits) + " |\n|---|" + "---|" * len(splits))
    for v in variants:
        cells = []
        for s in splits:
            e = [r["interaction_error_m"] for _, r in res[v].get(s, []) if
                 "interaction_error_m" in r]  # fmt: skip
            cells.append(f"{100 * sum(e) / len(e):.1f}" if e else "-")
        print(f"| {v} | " + " | ".join(cells) + " |")
    print("\nRetarget probe: plan end to the new target (cm) / plans ending nearer it, "
          "mean over seeds (per action type where recorded):\n")
    print("| variant | split | all | grasp | release |\n|---|---|---|---|---|")
    for v in variants:
        for s in splits:
            pr = [r["probe"] for _, r in res[v].get(s, []) if "probe" in r]
            if not pr:
                continue
            cells = [f"{100 * sum(x['new_error_m'] for x in pr) / len(pr):.1f} / "
                     f"{100 * sum(x['closer_fraction'] for x in pr) / len(pr):.0f} %"]
            for kind in ("grasp", "release"):
                by = [x["by_action"][kind] for x in pr if kind in x.get("by_action", {})]
                cells.append(f"{100 * sum(b['new_error_m'] for b in by) / len(by):.1f} / "
                             f"{100 * sum(b['closer_fraction'] for b in by) / len(by):.0f} %"
                             if by else "-")  # fmt: skip
            print(f"| {v} | {s} | " + " | ".join(cells) + " |")
    print("\nSubtasks completed when reached, by action type, pooled over splits and seeds:\n")
    kinds = ("grasp", "release", "close")
    print("| variant | " + " | ".join(kinds) + " |\n|---|" + "---|" * len(kinds))
    for v in variants:
        reached, done = defaultdict(int), defaultdict(int)
        for s in splits:
            reg = _registries(a.splits, s)
            for _, r in res[v].get(s, []):
                for ep in r.get("per_episode", []):
                    types = reg[ep["episode"].split("#")[0]]
                    c = int(ep["subtasks_completed"])
                    for j, kind in enumerate(types):
                        if j <= c:
                            reached[kind] += 1
                            done[kind] += int(j < c)
        print(f"| {v} | " + " | ".join(_cell(done[k], reached[k]) for k in kinds) + " |")


if __name__ == "__main__":
    main()
