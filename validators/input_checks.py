"""The data contract's loader-level input checks as ``rrs validate`` results.

One :class:`~validators.report.CheckResult` per check of :mod:`dataset_tools.integrity`
(``input.files``, ``input.columns``, ``input.episodes``, ``input.finite``,
``input.timestamps``, ``input.videos``); a failure names the file, episode and frame.
The checker is the contract layer's, shared by every stage that loads a dataset, so
``rrs validate`` fails on exactly what the other commands refuse to load.
"""

from __future__ import annotations

from pathlib import Path

from dataset_tools.integrity import find_problems
from validators.report import CheckResult, CheckStatus

CHECKS = ("files", "columns", "episodes", "finite", "timestamps", "videos")


def check_inputs(root: str | Path) -> list[CheckResult]:
    """Run the input checks; a check after a ``files`` failure is skipped."""
    problems = find_problems(root)
    out = []
    for name in CHECKS:
        found = [p.message for p in problems if p.check == name]
        if found:
            more = f"; ... ({len(found)} in all)" if len(found) > 3 else ""
            details = "; ".join(found[:3]) + more
            out.append(
                CheckResult(f"input.{name}", CheckStatus.FAIL, details, len(found), len(found))
            )
        elif any(p.check == "files" for p in problems):
            out.append(CheckResult(f"input.{name}", CheckStatus.SKIP, "skipped: files missing"))
        else:
            out.append(CheckResult(f"input.{name}", CheckStatus.PASS, "ok", 1, 0))
    return out
