"""Typed validation results: one :class:`CheckResult` per check, gathered in a report.

Every check returns a :class:`CheckResult` with a :class:`CheckStatus` and human-readable
details with figures; a :class:`ValidationReport` collects them, says whether the dataset
passed (no ``FAIL``), prints a one-screen summary and converts to JSON.
"""

from __future__ import annotations

import enum
import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any


class CheckStatus(enum.Enum):
    """Outcome of one check."""

    PASS = "pass"
    WARN = "warn"  # suspicious, does not fail the dataset
    FAIL = "fail"
    SKIP = "skip"  # not applicable (e.g. no label sets, no simulator state)


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check.

    Attributes:
        name: Dotted check name, e.g. ``"trajectory.limits"``.
        status: Outcome.
        details: Explanation with figures; for failures the first offending items.
        checked: Number of items (frames, label sets, features) the check looked at.
        failed: Number of those that failed.
        figures: Named numbers behind the verdict (worst values, rates), SI units.
    """

    name: str
    status: CheckStatus
    details: str
    checked: int = 0
    failed: int = 0
    figures: Mapping[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Whether the check did not fail."""
        return self.status is not CheckStatus.FAIL

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "name": self.name,
            "status": self.status.value,
            "details": self.details,
            "checked": self.checked,
            "failed": self.failed,
            "figures": {k: float(v) for k, v in self.figures.items()},
        }


def tally(
    name: str,
    failures: list[str],
    checked: int,
    *,
    what: str,
    figures: Mapping[str, float] | None = None,
    show: int = 3,
    warn_only: bool = False,
) -> CheckResult:
    """A result from the list of failure descriptions among ``checked`` items.

    Args:
        name: Check name.
        failures: One description per failing item (with figures).
        checked: Items checked; 0 gives ``SKIP``.
        what: Plural noun of the items, for the details ("label sets").
        figures: Figures to attach.
        show: Failures quoted in the details.
        warn_only: Failures give ``WARN`` instead of ``FAIL``.
    """
    figs = dict(figures or {})
    if checked == 0:
        return CheckResult(name, CheckStatus.SKIP, f"no {what} to check", 0, 0, figs)
    if not failures:
        return CheckResult(name, CheckStatus.PASS, f"{checked} {what} ok", checked, 0, figs)
    status = CheckStatus.WARN if warn_only else CheckStatus.FAIL
    quoted = "; ".join(failures[:show]) + ("; ..." if len(failures) > show else "")
    details = f"{len(failures)} of {checked} {what}: {quoted}"
    return CheckResult(name, status, details, checked, len(failures), figs)


@dataclass
class ValidationReport:
    """All check results of one dataset, plus the physics-replay table when it ran.

    Attributes:
        dataset: The dataset root.
        results: One result per check, in the order they ran.
        replay: Replay success by group (``"method=rrs"``, ``"action_type=grasp"``), each
            ``{"trials": n, "successes": s, "rate": s / n}``.
        seconds: Wall time of the validation, s.
    """

    dataset: str
    results: list[CheckResult] = field(default_factory=list)
    replay: dict[str, dict[str, float]] = field(default_factory=dict)
    seconds: float = 0.0

    def extend(self, results: Iterable[CheckResult]) -> None:
        """Append results."""
        self.results.extend(results)

    @property
    def ok(self) -> bool:
        """Whether no check failed."""
        return all(r.ok for r in self.results)

    def counts(self) -> dict[str, int]:
        """Number of checks per status."""
        c = Counter(r.status.value for r in self.results)
        return {s.value: c.get(s.value, 0) for s in CheckStatus}

    def to_text(self) -> str:
        """A one-screen human summary."""
        c = self.counts()
        verdict = "PASSED" if self.ok else "FAILED"
        lines = [
            f"validate {self.dataset}: {verdict} ({c['pass']} pass, {c['warn']} warn, "
            f"{c['fail']} fail, {c['skip']} skip) in {self.seconds:.1f} s"
        ]
        for r in self.results:
            lines.append(f"  [{r.status.value:4}] {r.name:28} {r.details}")
        if self.replay:
            lines.append("  physics replay success:")
            for group, v in self.replay.items():
                lines.append(
                    f"    {group:26} {int(v['successes'])}/{int(v['trials'])} "
                    f"= {100 * v['rate']:.1f} %"
                )
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (what ``--json`` writes)."""
        return {
            "dataset": self.dataset,
            "ok": self.ok,
            "counts": self.counts(),
            "results": [r.to_dict() for r in self.results],
            "replay": self.replay,
            "seconds": self.seconds,
        }


def tally_per_check(
    prefix: str,
    per_item: Iterable[Mapping[str, tuple[float, str]]],
    checks: Sequence[str],
    *,
    what: str,
    lower_is_worse: Sequence[str] = (),
) -> list[CheckResult]:
    """One result per check from per-item ``{check: (figure, failure or "")}`` outcomes.

    Args:
        prefix: Check-name prefix, e.g. ``"trajectory"``.
        per_item: Each item's outcomes, keyed by check name.
        checks: The checks, in report order.
        what: Plural noun of the items ("label sets").
        lower_is_worse: Checks whose worst figure is the smallest (a minimum distance);
            the others report the largest.

    Returns:
        ``tally`` of every check, with its worst figure attached when items were checked.
    """
    fails: dict[str, list[str]] = {k: [] for k in checks}
    worst = {k: math.inf if k in lower_is_worse else 0.0 for k in checks}
    n = 0
    for outcome in per_item:
        n += 1
        for k, (fig, msg) in outcome.items():
            worst[k] = min(worst[k], fig) if k in lower_is_worse else max(worst[k], fig)
            if msg:
                fails[k].append(msg)
    return [
        tally(f"{prefix}.{k}", fails[k], n, what=what, figures={"worst": worst[k]} if n else None)
        for k in checks
    ]
