"""The Act page's state as JSON: the registry, the current subtask, readings, timings."""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import asdict
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from rrs.dashboard.live import Live


class ActView(Protocol):
    """What the page's state is read from (:class:`rrs.dashboard.act.ActSession` has it)."""

    @property
    def live(self) -> Live | None: ...
    @property
    def running(self) -> bool: ...
    @property
    def message(self) -> str: ...
    @property
    def error(self) -> bool: ...
    @property
    def clicked(self) -> dict[int, str]: ...
    @property
    def tick_ms(self) -> Collection[float]: ...
    @property
    def query_ms(self) -> Collection[float]: ...

#: Completion readings the page plots (the latest ones).
PLOTTED = 240


def _mean(values: Any) -> float | None:
    return round(float(np.mean(values)), 2) if len(values) else None


def act_state(session: ActView) -> dict[str, Any]:
    """What the page shows (``tcp`` is the simulator's TCP, m, for tests and the page)."""
    live = session.live
    base: dict[str, Any] = {"opened": live is not None, "running": session.running,
                            "message": session.message, "error": session.error}  # fmt: skip
    if live is None:
        return base
    runner = live.runner
    subtasks = [{"index": i, "action_type": s.action_type, "target": s.target,
                 "retargeted": runner.retargeted(i), "clicked": session.clicked.get(i)}
                for i, s in enumerate(live.registry)]  # fmt: skip
    out = runner.last_output
    return {**base, "config": asdict(live.config), "instruction": live.instruction,
            "subtasks": subtasks, "current": runner.current_subtask, "done": runner.done,
            "env_steps": runner.env_steps, "completions": list(runner.completions[-PLOTTED:]),
            "readings": len(runner.completions), "cameras": list(live.robot.cameras),
            "resolution": live.config.resolution,
            "tcp": [round(float(v), 4) for v in live.robot.tcp_position()],
            "plan": None if out is None else np.round(out.plan, 4).tolist(),
            "step_ms": _mean(session.tick_ms), "query_ms": _mean(session.query_ms)}  # fmt: skip
