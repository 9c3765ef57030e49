"""One demo episode as a job: episode index in, the recorded successful attempt out.

Episode ``i`` draws its task and layout from ``SeedSequence([seed, i, attempt])`` and the
simulator is reset for every attempt, so a job depends only on ``i`` and the options: it
gives the same episode in this process, in a worker process or as a Ray task
(:mod:`dataset_tools.engine`), and the writer gets the same bytes.

With a perturbation (:class:`~examples.perturbation.JointNoise`) and ``noisy_copies`` K,
episode ``i`` is copy ``i % (K + 1)`` of layout group ``i // (K + 1)``: copy 0 is the clean
demonstration (the same episode the unperturbed dataset has at index ``i // (K + 1)``), the
other copies replay its task and layout with noise drawn from
``SeedSequence([seed, group, attempt, copy, retry])``. With K = 0 every episode is
perturbed.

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
from examples.operator import operator_style
from examples.perturbation import JointNoise, OrnsteinUhlenbeck
from examples.tasks import make_task
from rrs.core.errors import RainError


@dataclass(frozen=True)
class DemoJobs:
    """What every episode job shares.

    Attributes:
        robot: The rig's name.
        resolution: Square image size, pixels.
        kind: ``"ee_delta"`` or ``"joint"``.
        seed: The dataset's seed.
        families: Task families, used round-robin.
        max_attempts: Attempts per episode before giving up (and noise draws per layout).
        noise: The perturbation of the executed joint targets.
        noisy_copies: Perturbed copies recorded after each clean layout (0: every episode
            is perturbed when ``noise`` is enabled).
        operator: How the leader's gripper is worked (:data:`examples.operator.OPERATORS`).
        segmentation: Whether the simulator's instance ids are rendered (they are stored
            unless the dataset is written like a recording).
    """

    robot: str
    resolution: int
    kind: str
    seed: int
    families: tuple[str, ...]
    max_attempts: int
    noise: JointNoise = JointNoise()
    noisy_copies: int = 0
    operator: str = "script"
    segmentation: bool = True

    def placement(self, i: int) -> tuple[int, int, bool]:
        """Episode ``i`` as (layout group, copy, perturbed)."""
        group, copy = divmod(i, self.noisy_copies + 1)
        return group, copy, self.noise.enabled and (copy > 0 or self.noisy_copies == 0)

    @property
    def key(self) -> tuple[str, int, str, str, bool]:
        """What a simulator and demonstrator are built from."""
        return self.robot, self.resolution, self.kind, self.operator, self.segmentation


@dataclass
class DemoOutcome:
    """A job's result.

    Attributes:
        episode: The successful attempt.
        attempts: Attempts made (the last one succeeded).
        copy: The copy of its layout group (0: the first).
        perturbed: Whether the executed targets carried noise.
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
    copy: int = 0
    perturbed: bool = False


_SIMS: dict[tuple[str, int, str, str, bool], tuple[Any, Any]] = {}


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
        style = operator_style(jobs.robot, jobs.operator)
        demo = rig.new_demonstrator(sim, jobs.resolution, rig.action_space(jobs.kind), style,
                                    jobs.segmentation)
        _SIMS[jobs.key] = (sim, demo)
    return _SIMS[jobs.key]


def demo_episode(i: int, jobs: DemoJobs) -> DemoOutcome:
    """Record episode ``i``: attempts until the simulator judges one a success.

    A perturbed copy draws new noise for a layout whose attempt failed at the task (the
    noise may have spoilt it) and moves to the next layout attempt only when planning
    failed or ``max_attempts`` noise draws did.

    Raises:
        RainError: ``max_attempts`` attempts failed.
    """
    t0 = time.perf_counter()
    sim, demo = _simulator(jobs)
    rig = get_rig(jobs.robot)
    group, copy, perturbed = jobs.placement(i)
    fam = jobs.families[group % len(jobs.families)]
    render0 = demo.render_seconds
    discarded: Counter[str] = Counter()
    dt, tries = float(sim.model.opt.timestep), 0
    for attempt in range(jobs.max_attempts):
        rng = np.random.default_rng(np.random.SeedSequence([jobs.seed, group, attempt]))
        task, layout = make_task(fam, rng), rig.sample_layout(rng)
        for retry in range(jobs.max_attempts if perturbed else 1):
            if perturbed:
                seq = np.random.SeedSequence([jobs.seed, group, attempt, copy, retry])
                ep = demo.run(task, layout, noise=OrnsteinUhlenbeck(
                    jobs.noise, dim=len(demo.planner.posture), dt=dt,
                    rng=np.random.default_rng(seq)))  # fmt: skip
            else:
                ep = demo.run(task, layout)
            tries += 1
            if ep.status is DemoStatus.SUCCESS:
                cameras = camera_calibration(sim, jobs.resolution, rig.cameras, rig.ee_body)
                return DemoOutcome(ep, tries, cameras, discarded, demo.render_seconds - render0,
                                   time.perf_counter() - t0, copy, perturbed)  # fmt: skip
            discarded[ep.status.value] += 1
            if ep.status is DemoStatus.PLANNING_FAILED:
                break
    raise RainError(f"episode {i} ({fam}): {jobs.max_attempts} attempts failed; "
                    f"last: {ep.reason}")  # fmt: skip
