"""``rrs eval``: closed-loop success (and open-loop errors) of checkpoints on the splits.

Several checkpoints can be evaluated in one call: they share the simulator and the rendered
open-loop samples, and each row of the result names its checkpoint's variant (by default
the checkpoint directory's name).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from annotators.progress import DEFAULT_COMPLETION_WINDOW
from examples.demo_rig import get_rig
from examples.evaluation.closed_loop import SplitResult, evaluate_split
from examples.evaluation.configuration_eval import EvalRequest
from examples.evaluation.open_loop import collect_samples, open_loop_errors
from examples.evaluation.oracle import oracle_split
from examples.evaluation.probe import collect_probe_samples, probe
from examples.evaluation.splits import check_split_names, load_split
from examples.evaluation.switching import collect_readings, switch_scores
from examples.evaluation.table import TableRow
from examples.sim import TabletopSim
from rain_model.completion_filter import COMPLETION_FILTERS


@dataclass
class EvalSummary:
    """What ``rrs eval`` measured: ``results[variant][split]`` dictionaries."""

    checkpoints: dict[str, str]
    splits: list[str]
    results: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    seconds: float = 0.0

    def rows(self) -> list[TableRow]:
        """One :class:`TableRow` per variant."""
        out = []
        for v, per in self.results.items():
            ol = {s: r for s, r in per.items() if "interaction_error_m" in r}
            per = {s: r for s, r in per.items() if "successes" in r}
            out.append(TableRow(
                v, {s: r["successes"] for s, r in per.items()},
                {s: r["episodes"] for s, r in per.items()},
                {s: r["interaction_error_m"] for s, r in ol.items()},
                {s: r["chunk_mae"] for s, r in ol.items()},
            ))  # fmt: skip
        return out

    def to_text(self) -> str:
        """A one-screen summary."""
        lines = [f"rrs eval: {len(self.checkpoints)} checkpoint(s), {self.seconds:.0f} s"]
        for v, per in self.results.items():
            lines.append(f"  {v} ({self.checkpoints[v]})")
            for s, r in per.items():
                ol = (f", plan end err {100 * r['interaction_error_m']:.1f} cm, chunk MAE "
                      f"{r['chunk_mae']:.3f}" if "interaction_error_m" in r else "")  # fmt: skip
                cl = (f"success {r['successes']}/{r['episodes']} {r['outcomes']}"
                      if "successes" in r else "")  # fmt: skip
                lines.append(f"    {s:7s} {cl}{ol}")
                if "probe" in r:
                    pr = r["probe"]
                    lines.append(f"            probe ({pr['samples']} queries): plan end "
                                 f"{100 * pr['new_error_m']:.1f} cm from the new target, "
                                 f"{100 * pr['orig_error_m']:.1f} cm from the original; closer "
                                 f"to the new {100 * pr['closer_fraction']:.0f} %, completion "
                                 f"{pr['completion']:.2f}")  # fmt: skip
        return "\n".join(lines)


def _closed_loop_entry(res: SplitResult) -> dict[str, Any]:
    return {
        "successes": sum(e.success for e in res.episodes),
        "episodes": len(res.episodes), "success_rate": res.success_rate,
        "outcomes": res.outcomes(),
        "per_episode": [asdict(e) | {"outcome": e.outcome.value} for e in res.episodes],
    }  # fmt: skip


def evaluate(req: EvalRequest) -> EvalSummary:
    """Run the closed-loop (and open-loop) evaluation of ``req``."""
    import torch

    from rain_model.policy import RainPolicy

    if req.threads:
        torch.set_num_threads(req.threads)
    t0 = time.perf_counter()
    names = check_split_names(req.splits)
    variants = req.variants or tuple(Path(c).name for c in req.checkpoints)
    policies = {v: RainPolicy.from_pretrained(c, device=req.device)
                for v, c in zip(variants, req.checkpoints, strict=True)}  # fmt: skip
    if req.completion_filter is not None:
        for policy in policies.values():
            policy.config = policy.config.replace(deploy={"completion_filter":
                                                          req.completion_filter})  # fmt: skip
    summary = EvalSummary(dict(zip(variants, req.checkpoints, strict=True)), list(names))
    oracle_space = None
    if req.oracle:
        summary.checkpoints["oracle"] = "ground-truth chunks and completion labels"
        oracle_space = get_rig("panda").action_space(req.oracle_action_space)
    with TabletopSim() as sim:
        for name in names:
            split = load_split(name)
            if req.max_episodes:
                split = type(split)(split.name, split.description,
                                    split.episodes[: req.max_episodes])  # fmt: skip
            if req.oracle:
                summary.results.setdefault("oracle", {})[name] = _closed_loop_entry(
                    oracle_split(split, window=DEFAULT_COMPLETION_WINDOW, sim=sim,
                                 action_space=oracle_space)  # fmt: skip
                )
            if not policies:
                continue
            first = next(iter(policies.values())).config.model
            views = first.views
            samples = (collect_samples(split, sim=sim, views=views, render_size=req.render_size,
                                       stride=req.stride, action_space=first.action_space)
                       if req.open_loop else [])  # fmt: skip
            probes = (collect_probe_samples(split, sim=sim, views=views,
                                            render_size=req.render_size, stride=req.stride)
                      if req.probe else [])  # fmt: skip
            for v, policy in policies.items():
                entry: dict[str, Any] = {}
                if req.closed_loop:
                    entry = _closed_loop_entry(evaluate_split(
                        policy, split.repeated(req.repeats), sim=sim, render_size=req.render_size,
                        progress=req.progress))  # fmt: skip
                if probes:
                    entry["probe"] = probe(policy, name, probes).to_dict()
                if req.switching:
                    readings = collect_readings(policy, split, sim=sim, views=views,
                                                window=DEFAULT_COMPLETION_WINDOW,
                                                render_size=req.render_size)  # fmt: skip
                    d = policy.config.deploy
                    entry["switching"] = {f: switch_scores(
                        readings, completion_filter=f, threshold=d.switch_threshold,
                        consecutive=d.switch_consecutive) for f in COMPLETION_FILTERS}  # fmt: skip
                if samples:
                    ol = open_loop_errors(policy, name, samples)
                    entry |= {"samples": ol.samples, "chunk_mae": ol.chunk_mae,
                              "interaction_error_m": ol.interaction_error_m}  # fmt: skip
                summary.results.setdefault(v, {})[name] = entry
    summary.seconds = time.perf_counter() - t0
    return summary
