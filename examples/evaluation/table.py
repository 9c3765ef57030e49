"""The evaluation table: closed-loop success per split and average, open-loop errors; chart.

:func:`write_table` writes a Markdown file whose first table is parsed back by
:func:`read_table` (success in percent with the episode counts), a second table of
open-loop errors, and :func:`plot_table` a grouped bar chart (PNG) of the success rates.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from rrs.core.errors import DatasetError


@dataclass(frozen=True)
class TableRow:
    """One evaluated policy (a variant of the ablation).

    Attributes:
        variant: Row label, e.g. ``"rrs"``.
        successes: Successful episodes per split.
        episodes: Episodes per split.
        interaction_error_m: Mean open-loop interaction-point error per split, m.
        chunk_mae: Mean open-loop action-chunk error per split (action units).
    """

    variant: str
    successes: Mapping[str, int]
    episodes: Mapping[str, int]
    interaction_error_m: Mapping[str, float] = field(default_factory=dict)
    chunk_mae: Mapping[str, float] = field(default_factory=dict)

    def rate(self, split: str) -> float:
        """Success rate on ``split`` (0 when it has no episodes)."""
        n = self.episodes.get(split, 0)
        return self.successes.get(split, 0) / n if n else 0.0

    def average(self, splits: Sequence[str]) -> float:
        """Unweighted mean of the per-split success rates."""
        return sum(self.rate(s) for s in splits) / len(splits) if splits else 0.0


def to_markdown(rows: Sequence[TableRow], splits: Sequence[str]) -> str:
    """The success table, then the open-loop table when any row has open-loop figures."""
    head = "| variant | " + " | ".join(splits) + " | average |"
    lines = [head, "|" + "---|" * (len(splits) + 2)]
    for r in rows:
        cells = [f"{100 * r.rate(s):.1f} ({r.successes.get(s, 0)}/{r.episodes.get(s, 0)})"
                 for s in splits]  # fmt: skip
        avg = f"{100 * r.average(splits):.1f}"
        lines.append(f"| {r.variant} | " + " | ".join(cells) + f" | {avg} |")
    if any(r.interaction_error_m for r in rows):
        lines += ["", "| variant | split | interaction-point error (cm) | action-chunk MAE |",
                  "|---|---|---|---|"]  # fmt: skip
        for r in rows:
            for s in splits:
                if s in r.interaction_error_m:
                    lines.append(f"| {r.variant} | {s} | {100 * r.interaction_error_m[s]:.2f} | "
                                 f"{r.chunk_mae[s]:.4f} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def write_table(path: str | Path, rows: Sequence[TableRow], splits: Sequence[str], *,
                preamble: str = "", epilogue: str = "") -> Path:  # fmt: skip
    """Write ``preamble``, the tables and ``epilogue`` as Markdown to ``path``."""
    path = Path(path)
    parts: tuple[str, ...] = (preamble.strip(), to_markdown(rows, splits).strip(), epilogue.strip())
    parts = tuple(p for p in parts if p)
    path.write_text("\n\n".join(parts) + "\n")
    return path


_CELL = re.compile(r"^\s*(-?[\d.]+) \((\d+)/(\d+)\)\s*$")


def read_table(path: str | Path) -> tuple[list[str], list[TableRow]]:
    """Parse the success table of a file written by :func:`write_table`: (splits, rows)."""
    lines = Path(path).read_text().splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.startswith("| variant |")), None)
    if start is None or not lines[start].rstrip().endswith("| average |"):
        raise DatasetError(f"{path}: no success table (a '| variant | ... | average |' header)")
    splits = [c.strip() for c in lines[start].strip("| \n").split("|")][1:-1]
    rows = []
    for ln in lines[start + 2 :]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip().strip("|").split("|")]
        succ, eps = {}, {}
        for s, cell in zip(splits, cells[1:-1], strict=True):
            m = _CELL.match(cell)
            if m is None:
                raise DatasetError(f"{path}: cannot read cell {cell!r} of split {s!r}")
            succ[s], eps[s] = int(m.group(2)), int(m.group(3))
        rows.append(TableRow(cells[0], succ, eps))
    return splits, rows


def plot_table(path: str | Path, rows: Sequence[TableRow], splits: Sequence[str], *,
               title: str = "closed-loop success") -> Path:  # fmt: skip
    """Grouped bars: success (%) per split and the average, one colour per variant."""
    series = {r.variant: [100 * r.rate(s) for s in splits] + [100 * r.average(splits)]
              for r in rows}  # fmt: skip
    return plot_bars(path, [*splits, "average"], series, title=title)


def plot_bars(path: str | Path, groups: Sequence[str], series: Mapping[str, Sequence[float]], *,
              errors: Mapping[str, Sequence[float]] | None = None,
              title: str = "closed-loop success", ylabel: str = "success (%)") -> Path:  # fmt: skip
    """Grouped bar chart (PNG): one bar per series in each group, optional error bars.

    Args:
        path: PNG to write.
        groups: Group labels along x (e.g. the splits).
        series: Values per series (e.g. per variant), one per group, in percent.
        errors: Half-lengths of the error bars per series (e.g. one standard error).
        title: Chart title.
        ylabel: y-axis label.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    width = 0.8 / max(len(series), 1)
    fig, ax = plt.subplots(figsize=(1.6 * len(groups) + 2, 3.6))
    for k, (name, vals) in enumerate(series.items()):
        xs = [g + (k - (len(series) - 1) / 2) * width for g in range(len(groups))]
        err = None if errors is None else list(errors[name])
        bars = ax.bar(xs, list(vals), width, label=name, yerr=err, capsize=3 if err else 0)
        ax.bar_label(bars, fmt="%.0f", fontsize=7)
    ax.set_xticks(range(len(groups)), list(groups))
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 105)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
