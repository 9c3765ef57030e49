"""``rrs run``: the Act page's loop without the page, for scripts.

It opens the same :class:`~rrs.dashboard.live.Live` loop, optionally clicks a pixel first
(click-to-act: the first subtask retargeted to the object there), ticks until every
subtask is done or ``steps`` actions ran, and returns a summary.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from examples.robot_env import IMAGE_PREFIX
from rrs.core.errors import ConfigError
from rrs.dashboard.config import ActConfig
from rrs.dashboard.live import open_live


@dataclass(frozen=True)
class RunSummary:
    """What ``rrs run`` did.

    Attributes:
        instruction: The task.
        env_steps: Actions executed.
        subtasks: Registry length.
        subtasks_completed: Subtasks the Progress Head switched past.
        switches: Environment step of each switch.
        tcp: Final TCP position (3,), m.
        step_ms: Mean time of a tick without a query (observe, progress, act), ms.
        query_ms: Mean time of a tick with a policy query, ms.
    """

    instruction: str
    env_steps: int
    subtasks: int
    subtasks_completed: int
    switches: tuple[int, ...]
    tcp: tuple[float, float, float]
    step_ms: float
    query_ms: float

    def to_text(self) -> str:
        x, y, z = self.tcp
        return (f"rrs run: {self.instruction!r}: {self.subtasks_completed}/{self.subtasks} "
                f"subtasks in {self.env_steps} steps (switches at {list(self.switches)}); "
                f"TCP ({x:.3f}, {y:.3f}, {z:.3f}) m; tick {self.step_ms:.1f} ms, "
                f"query tick {self.query_ms:.1f} ms")  # fmt: skip


def run_headless(cfg: ActConfig, *, steps: int,
                 click: tuple[str, int, int] | None = None) -> RunSummary:  # fmt: skip
    """Run ``cfg``'s loop for at most ``steps`` actions (``click``: view, x, y first)."""
    if steps < 1:
        raise ConfigError(f"steps={steps}: must be at least 1")
    live = open_live(cfg)
    try:
        if click is not None:
            view, x, y = click
            if view not in live.robot.cameras:
                raise ConfigError(f"--click camera {view!r}: the robot's cameras are "
                                  f"{list(live.robot.cameras)}")  # fmt: skip
            live.env.observe()
            follower = live.follow(view, (x, y))
            live.runner.retarget(0, lambda obs: {
                view: follower.update(obs[IMAGE_PREFIX + view]).astype(np.float32)})  # fmt: skip
        ticks: list[float] = []
        queries: list[float] = []
        while not live.runner.done and live.runner.env_steps < steps:
            t0 = time.perf_counter()
            tick = live.runner.tick(live.env)
            (queries if tick.queried else ticks).append(1e3 * (time.perf_counter() - t0))
        r = live.runner
        return RunSummary(live.instruction, r.env_steps, len(live.registry),
                          min(r.current_subtask, len(live.registry)),
                          tuple(s.env_step for s in r.switches),
                          tuple(float(v) for v in live.robot.tcp_position()),  # type: ignore[arg-type]
                          float(np.mean(ticks)) if ticks else 0.0,
                          float(np.mean(queries)) if queries else 0.0)  # fmt: skip
    finally:
        live.close()
