"""Open-loop errors on held-out demonstrations: final plan waypoint and action chunk.

The scripted demonstrator solves each episode of a split (physics only); every ``stride``-th
frame from a subtask's start up to its interaction frame is restored from the recorded
simulator state and rendered, and the policy is queried with the subtask's action type and
target masks. Against the demonstration:

- interaction-point error: ``|plan[-1] - p_int|`` (m), ``p_int`` the TCP position (forward
  kinematics of the joint state) at the subtask's interaction frame, which is what the
  annotators put as the plan's last waypoint;
- action-chunk error: mean absolute difference to the next ``H`` recorded actions, over the
  steps before the episode's end, in the dataset's action units.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import ActionSpace
from examples import scene
from examples.demonstrator import Demonstrator, DemoStatus, Episode
from examples.evaluation.splits import EpisodeSpec, Split
from examples.sim import CAMERAS, TabletopSim
from rain_model.configuration_rain import PRIVILEGED_TARGET
from rrs.core.errors import ConfigError, RainError

if TYPE_CHECKING:
    from rain_model.policy import RainPolicy

IMAGE_PREFIX = "observation.images."


@dataclass(frozen=True)
class OpenLoopSample:
    """One query with its demonstrated answer.

    Attributes:
        episode: Episode id. action_type, target: the subtask queried.
        observation: Images per view and ``observation.state``.
        masks: Target mask (H, W) per view.
        interaction_point: Demonstrated interaction point (3,), m.
        chunk: The next recorded actions (H, A); rows past the episode's end are zeros.
        valid: (H,) bool, rows inside the episode.
    """

    episode: str
    action_type: str
    target: str
    observation: dict[str, Any]
    masks: dict[str, NDArray[np.float32]]
    interaction_point: NDArray[np.float64]
    chunk: NDArray[np.float32]
    valid: NDArray[np.bool_]


@dataclass(frozen=True)
class OpenLoopResult:
    """Mean errors of one policy on one split's samples."""

    split: str
    samples: int
    interaction_error_m: float
    chunk_mae: float


def demonstrations(split: Split, demo: Demonstrator) -> Iterator[tuple[EpisodeSpec, Episode]]:
    """Every episode of ``split`` as ``demo`` performs it; raises if one is not solved."""
    for spec in split.episodes:
        ep = demo.run(spec.task, spec.layout)
        if ep.status is not DemoStatus.SUCCESS:
            raise RainError(f"{spec.id}: the demonstrator failed ({ep.reason})")
        yield spec, ep


def collect_samples(split: Split, *, sim: TabletopSim, views: Sequence[str] = CAMERAS,
                    render_size: int = 64, stride: int = 8, chunk_size: int = 16,
                    action_space: ActionSpace | None = None) -> list[OpenLoopSample]:  # fmt: skip
    """Demonstrate every episode of ``split`` and render every ``stride``-th frame.

    ``action_space`` is the policy's (its dataset's), so the recorded chunks are in its units:
    EE deltas (default, LIBERO's) or joint-absolute targets.
    """
    if stride < 1 or chunk_size < 1:
        raise ConfigError(f"stride={stride}, chunk_size={chunk_size}: both must be >= 1")
    demo = Demonstrator(sim, render_size=None, action_space=action_space)
    out: list[OpenLoopSample] = []
    for spec, ep in demonstrations(split, demo):
        actions, n = ep.actions, len(ep.frames)
        for rec in ep.subtasks:
            p_int = demo.robot.fk(ep.frames[rec.interaction_frame].state[:7].astype(float))[0]
            tid = scene.INSTANCE_IDS[rec.spec.target]
            for t in range(rec.start, rec.interaction_frame + 1, stride):
                sim.set_state(ep.frames[t].sim_state)
                obs: dict[str, Any] = {"observation.state": ep.frames[t].state}
                masks = {}
                for v in views:
                    frame = sim.render(v, render_size)
                    obs[IMAGE_PREFIX + v] = frame.rgb
                    masks[v] = (frame.instances == tid).astype(np.float32)
                idx = np.arange(t, t + chunk_size)
                chunk = np.where((idx < n)[:, None], actions[np.minimum(idx, n - 1)], 0.0)
                out.append(OpenLoopSample(spec.id, rec.spec.action_type, rec.spec.target, obs,
                                          masks, p_int, chunk.astype(np.float32),
                                          idx < n))  # fmt: skip
    return out


def open_loop_errors(policy: RainPolicy, split: str, samples: Sequence[OpenLoopSample], *,
                     seed: int = 0) -> OpenLoopResult:  # fmt: skip
    """Mean interaction-point and chunk errors of ``policy`` over ``samples``."""
    if not samples:
        raise ConfigError(f"split {split!r}: no open-loop samples")
    point, chunk = [], []
    for s in samples:
        obs = {**s.observation, PRIVILEGED_TARGET: s.interaction_point}  # read if trained so
        out = policy.predict(obs, s.action_type, s.masks, seed=seed)
        point.append(float(np.linalg.norm(out.plan[-1] - s.interaction_point)))
        if out.chunk.shape[-1] != s.chunk.shape[-1]:
            raise ConfigError(f"split {split!r}: the open-loop actions have {s.chunk.shape[-1]} "
                              f"values and the policy's {out.chunk.shape[-1]}: evaluate "
                              "checkpoints of one action space together")  # fmt: skip
        h = min(len(out.chunk), len(s.chunk))
        valid = s.valid[:h]
        chunk.append(float(np.abs(out.chunk[:h][valid] - s.chunk[:h][valid]).mean()))
    return OpenLoopResult(split, len(samples), float(np.mean(point)), float(np.mean(chunk)))
