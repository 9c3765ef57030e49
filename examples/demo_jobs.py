"""One demo episode as a job: episode index in, the recorded successful attempt out.

Episode ``i`` draws its task and layout from ``SeedSequence([seed, i, attempt])`` and the
simulator is reset for every attempt, so a job depends only on ``i`` and the options: it
gives the same episode in this process, in a worker process or as a Ray task
(:mod:`dataset_tools.engine`), and the writer gets the same bytes.

Each process keeps one simulator and demonstrator (renderer) per option set and reuses
them across its jobs; the driver lends its own to in-process jobs (:func:`lend`).
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from examples.cameras import camera_calibration
from examples.demo_rig import get_rig
from examples.demonstrator import DemoStatus, Episode
from examples.tasks import make_task
from rrs.errors import RainError


@dataclass(frozen=True)
class DemoJobs:
    """What every episode job shares.

    Attributes:
        robot: The rig's name.
        resolution: Square image size, pixels.
        kind: ``"ee_delta"`` or ``"joint"``.
        seed: The dataset's seed.
        families: Task families, used round-robin.
        max_attempts: Attempts per episode before giving up.
    """

    robot: str
    resolution: int
    kind: str
    seed: int
    families: tuple[str, ...]
    max_attempts: int

    @property
    def key(self) -> tuple[str, int, str]:
        """What a simulator and demonstrator are built from."""
        return self.robot, self.resolution, self.kind


@dataclass
class DemoOutcome:
    """A job's result.

    Attributes:
        episode: The successful attempt.
        attempts: Attempts made (the last one succeeded).
        discarded: Failed attempts by status.
        render_s: Seconds spent rendering.
        seconds: Seconds of the whole job.
        cameras: The camera calibration (:func:`examples.cameras.camera_calibration`) in
            the simulator state the episode ended in.
    """

    episode: Episode
    attempts: int
    cameras: dict[str, dict[str, Any]]
    discarded: Counter[str] = field(default_factory=Counter)
    render_s: float = 0.0
    seconds: float = 0.0


_SIMS: dict[tuple[str, int, str], tuple[Any, Any]] = {}


@contextmanager
def lend(jobs: DemoJobs, sim: Any, demo: Any | None) -> Iterator[None]:
    """Let in-process jobs use the driver's ``sim`` and ``demo`` (None: no in-process jobs)."""
    if demo is None:
        yield
        return
    _SIMS[jobs.key] = (sim, demo)
    try:
        yield
    finally:
        _SIMS.pop(jobs.key, None)


def _simulator(jobs: DemoJobs) -> tuple[Any, Any]:
    if jobs.key not in _SIMS:  # a worker process: build once, keep for its later jobs
        rig = get_rig(jobs.robot)
        sim = rig.new_sim().__enter__()  # lives as long as the worker process
        _SIMS[jobs.key] = (sim, rig.new_demonstrator(sim, jobs.resolution,
                                                     rig.action_space(jobs.kind)))  # fmt: skip
    return _SIMS[jobs.key]


def demo_episode(i: int, jobs: DemoJobs) -> DemoOutcome:
    """Record episode ``i``: attempts until the simulator judges one a success.

    Raises:
        RainError: ``max_attempts`` attempts failed.
    """
    t0 = time.perf_counter()
    sim, demo = _simulator(jobs)
    rig = get_rig(jobs.robot)
    fam = jobs.families[i % len(jobs.families)]
    render0 = demo.render_seconds
    discarded: Counter[str] = Counter()
    for attempt in range(jobs.max_attempts):
        rng = np.random.default_rng(np.random.SeedSequence([jobs.seed, i, attempt]))
        task, layout = make_task(fam, rng), rig.sample_layout(rng)
        ep = demo.run(task, layout)
        if ep.status is DemoStatus.SUCCESS:
            cameras = camera_calibration(sim, jobs.resolution, rig.cameras, rig.ee_body)
            return DemoOutcome(ep, attempt + 1, cameras, discarded,
                               demo.render_seconds - render0, time.perf_counter() - t0)  # fmt: skip
        discarded[ep.status.value] += 1
    raise RainError(f"episode {i} ({fam}): {jobs.max_attempts} attempts failed; "
                    f"last: {ep.reason}")  # fmt: skip
