"""Pool ``rrs ablate`` results over training seeds: success mean +- standard error.

Each seed's work directory holds the ``eval.json`` of ``rrs eval`` (per-episode outcomes of
every variant on every split). A cell pools the episodes of one variant on one split over
all seeds; its success is the mean of the 0/1 outcomes and its standard error the sample
standard deviation of those outcomes over the square root of their number,
``sqrt(p (1 - p) / (n - 1))``. The ``all`` column pools every episode of every split. The
probe (:mod:`examples.evaluation.probe`) is pooled as the query-weighted mean of the seeds'
means, with the standard error of the per-seed means when there are two seeds or more.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from examples.ablation import VARIANTS
from rrs.core.errors import DatasetError

PROBE_FIELDS = ("new_error_m", "orig_error_m", "closer_fraction", "completion")
ALL = "all"


@dataclass(frozen=True)
class PooledCell:
    """Episodes of one variant on one split (or on every split), pooled over seeds.

    Attributes:
        successes: Successful episodes.
        episodes: Episodes.
        per_seed: ``(successes, episodes)`` of each seed, in input order.
    """

    successes: int
    episodes: int
    per_seed: tuple[tuple[int, int], ...] = ()

    @property
    def mean(self) -> float:
        """Success rate in [0, 1] (0 with no episodes)."""
        return self.successes / self.episodes if self.episodes else 0.0

    @property
    def stderr(self) -> float:
        """Standard error of the mean of the 0/1 outcomes (0 for fewer than two episodes)."""
        n, p = self.episodes, self.mean
        return math.sqrt(p * (1 - p) / (n - 1)) if n > 1 else 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"successes": self.successes, "episodes": self.episodes, "mean": self.mean,
                "stderr": self.stderr, "per_seed": [list(s) for s in self.per_seed]}  # fmt: skip


@dataclass(frozen=True)
class PooledProbe:
    """Probe figures of one variant on one split over seeds: means and standard errors."""

    samples: int
    mean: dict[str, float]
    stderr: dict[str, float]


@dataclass
class PooledAblation:
    """Every variant's pooled cells (``cells[variant][split]``) and probe entries."""

    sources: list[str]
    variants: list[str]
    splits: list[str]
    cells: dict[str, dict[str, PooledCell]] = field(default_factory=dict)
    probe: dict[str, dict[str, PooledProbe]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "sources": self.sources, "variants": self.variants, "splits": self.splits,
            "success": {v: {s: c.to_dict() for s, c in per.items()}
                        for v, per in self.cells.items()},
            "probe": {v: {s: {"samples": p.samples, "mean": p.mean, "stderr": p.stderr}
                          for s, p in per.items()} for v, per in self.probe.items()},
        }  # fmt: skip


def _eval_json(source: str | Path) -> tuple[Path, dict[str, Any]]:
    path = Path(source)
    path = path / "eval.json" if path.is_dir() else path
    if not path.is_file():
        raise DatasetError(f"{source}: no eval.json (an `rrs ablate --out` directory or the file)")
    try:
        data = json.loads(path.read_text())
        return path, data["results"]
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise DatasetError(f"{path}: not an `rrs eval --json` result ({exc})") from exc


def _outcomes(path: Path, variant: str, split: str, entry: dict[str, Any]) -> tuple[int, int]:
    episodes = entry.get("per_episode")
    if not isinstance(episodes, list):
        raise DatasetError(f"{path}: {variant}/{split} has no per-episode outcomes")
    names = [e.get("episode") for e in episodes]
    if len(set(names)) != len(names):
        raise DatasetError(f"{path}: {variant}/{split} lists an episode twice")
    return sum(e.get("outcome") == "success" for e in episodes), len(episodes)


def _pool_probe(entries: Sequence[dict[str, Any]]) -> PooledProbe:
    n = [int(e["samples"]) for e in entries]
    total = sum(n)
    mean, err = {}, {}
    for f in PROBE_FIELDS:
        vals = [float(e[f]) for e in entries]
        mean[f] = sum(k * v for k, v in zip(n, vals, strict=True)) / total if total else 0.0
        if len(vals) > 1:
            mu = sum(vals) / len(vals)
            sd = math.sqrt(sum((v - mu) ** 2 for v in vals) / (len(vals) - 1))
            err[f] = sd / math.sqrt(len(vals))
        else:
            err[f] = 0.0
    return PooledProbe(total, mean, err)


def pool_ablations(sources: Sequence[str | Path]) -> PooledAblation:
    """Pool the ``eval.json`` of several seeds' ``rrs ablate`` work directories.

    Args:
        sources: Work directories (or their ``eval.json`` files), one per training seed.

    Raises:
        DatasetError: A source is missing, unreadable, or evaluates other variants or
            splits than the first one.
    """
    if not sources:
        raise DatasetError("give at least one `rrs ablate` work directory")
    loaded = [_eval_json(s) for s in sources]
    first_path, first = loaded[0]
    order = [*VARIANTS, *sorted(set(first) - set(VARIANTS))]  # the ablation's order first
    variants = [v for v in order if v in first]
    if not variants:
        raise DatasetError(f"{first_path}: evaluates no variant")
    splits = [s for s, e in first[variants[0]].items() if "per_episode" in e]
    out = PooledAblation([str(p) for p, _ in loaded], variants, splits)
    for path, res in loaded:
        have = {v: sorted(s for s in per if "per_episode" in per[s]) for v, per in res.items()}
        want = {v: sorted(splits) for v in variants}
        if have != want:
            raise DatasetError(f"{path}: variants/splits {have} differ from {first_path}'s {want}")
    for v in variants:
        counts = {s: [_outcomes(p, v, s, r[v][s]) for p, r in loaded] for s in splits}
        counts[ALL] = [
            (sum(counts[s][k][0] for s in splits), sum(counts[s][k][1] for s in splits))
            for k in range(len(loaded))
        ]
        out.cells[v] = {s: PooledCell(sum(c[0] for c in cs), sum(c[1] for c in cs), tuple(cs))
                        for s, cs in counts.items()}  # fmt: skip
        probes = {s: [r[v][s]["probe"] for _, r in loaded if "probe" in r[v].get(s, {})]
                  for s in first[v]}  # fmt: skip
        out.probe[v] = {s: _pool_probe(e) for s, e in probes.items() if len(e) == len(loaded)}
    return out


def _cell(c: PooledCell) -> str:
    return f"{100 * c.mean:.1f} ± {100 * c.stderr:.1f} ({c.successes}/{c.episodes})"


def pooled_markdown(pooled: PooledAblation) -> str:
    """The pooled success table (percent ± one standard error, episodes) and probe table."""
    cols = [*pooled.splits, ALL]
    lines = [f"Success, % ± standard error (successes/episodes), pooled over "
             f"{len(pooled.sources)} seed(s):", "",
             "| variant | " + " | ".join(cols) + " |", "|" + "---|" * (len(cols) + 1)]  # fmt: skip
    lines += [f"| {v} | " + " | ".join(_cell(pooled.cells[v][s]) for s in cols) + " |"
              for v in pooled.variants if pooled.splits]  # fmt: skip
    probe = [(v, s, p) for v, per in pooled.probe.items() for s, p in per.items()]
    if probe:
        lines += ["", "Retarget probe, mean ± standard error over seeds:", "",
                  "| variant | split | queries | to new target (cm) | to original (cm) | "
                  "closer to new (%) | completion |", "|---|---|---|---|---|---|---|"]  # fmt: skip
        for v, s, p in probe:
            m, e = p.mean, p.stderr
            lines.append(
                f"| {v} | {s} | {p.samples} | {100 * m['new_error_m']:.1f} ± "
                f"{100 * e['new_error_m']:.1f} | {100 * m['orig_error_m']:.1f} ± "
                f"{100 * e['orig_error_m']:.1f} | {100 * m['closer_fraction']:.0f} ± "
                f"{100 * e['closer_fraction']:.0f} | {m['completion']:.2f} ± "
                f"{e['completion']:.2f} |"
            )
    return "\n".join(lines) + "\n"


def write_pooled(pooled: PooledAblation, out: str | Path) -> dict[str, Path]:
    """Write ``pooled.md``, ``pooled.json`` and (with closed-loop results) ``pooled.png``."""
    from examples.evaluation.table import plot_bars

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"markdown": out / "pooled.md", "json": out / "pooled.json"}
    sources = "\n".join(f"- {s}" for s in pooled.sources)
    paths["markdown"].write_text(f"# RRS ablation, pooled\n\nSources:\n\n{sources}\n\n"
                                 + pooled_markdown(pooled))  # fmt: skip
    paths["json"].write_text(json.dumps(pooled.to_dict(), indent=1))
    if pooled.splits:
        cols = [*pooled.splits, ALL]
        cells = pooled.cells
        paths["plot"] = plot_bars(
            out / "pooled.png", cols,
            {v: [100 * cells[v][s].mean for s in cols] for v in pooled.variants},
            errors={v: [100 * cells[v][s].stderr for s in cols] for v in pooled.variants},
            title=f"closed-loop success, mean ± SE over {len(pooled.sources)} seed(s)",
        )  # fmt: skip
    return paths
