"""Switch precision and recall of the Progress Head on demonstrations it did not see.

The completion labels are 1 in the last ``window`` seconds of a subtask (0.45 s: its last
10 frames at 20 fps) and 0 before. For every subtask of a split's demonstrations, every
frame from the subtask's start to its end is restored and rendered. The Progress Head is
queried on it with the subtask's action type and target masks, as the runner queries it
between chunks. The runner's rule (``deploy.switch_threshold`` 0.7,
``deploy.switch_consecutive`` 2) is then applied to the readings, as the runner reads them
(``deploy.completion_filter``):

- a switch is **correct** when it fires inside the labelled window, **early** before it;
- a subtask whose readings never fire is **missed**;
- precision = correct / fired, recall = correct / subtasks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from annotators.progress import DEFAULT_COMPLETION_WINDOW
from examples import scene
from examples.demonstrator import Demonstrator
from examples.evaluation.open_loop import demonstrations
from examples.evaluation.splits import Split
from examples.sim import CAMERAS, TabletopSim
from rain_model.completion_filter import COMPLETION_FILTERS, filtered
from rain_model.configuration_rain import PRIVILEGED_TARGET
from rrs.core.errors import choice_error

if TYPE_CHECKING:
    from rain_model.policy import RainPolicy

IMAGE_PREFIX = "observation.images."


@dataclass(frozen=True)
class SubtaskReadings:
    """The Progress Head's completion at every frame of one demonstrated subtask."""

    episode: str
    action_type: str
    completion: tuple[float, ...]  # frames start .. end
    window_start: int  # index into ``completion`` of the first frame labelled 1


def collect_readings(policy: RainPolicy, split: Split, *, sim: TabletopSim,
                     window: float = DEFAULT_COMPLETION_WINDOW,
                     views: Sequence[str] = CAMERAS,
                     render_size: int = 64) -> list[SubtaskReadings]:  # fmt: skip
    """Demonstrate every episode of ``split`` and query the Progress Head at every frame."""
    demo = Demonstrator(sim, render_size=None)
    out: list[SubtaskReadings] = []
    for spec, ep in demonstrations(split, demo):
        for rec in ep.subtasks:
            tid = scene.INSTANCE_IDS[rec.spec.target]
            p_int = demo.robot.fk(ep.frames[rec.interaction_frame].state[:7].astype(float))[0]
            readings = []
            for t in range(rec.start, rec.end + 1):
                sim.set_state(ep.frames[t].sim_state)
                obs: dict[str, Any] = {"observation.state": ep.frames[t].state,
                                       PRIVILEGED_TARGET: p_int}  # read if trained so
                masks = {}
                for v in views:
                    frame = sim.render(v, render_size)
                    obs[IMAGE_PREFIX + v] = frame.rgb
                    masks[v] = (frame.instances == tid).astype(np.float32)
                readings.append(policy.progress(obs, rec.spec.action_type, masks))
            first = max(rec.start, rec.end - round(window * sim.fps)) - rec.start
            out.append(SubtaskReadings(spec.id, rec.spec.action_type, tuple(readings), first))
    return out


def first_switch(readings: Sequence[float], *, threshold: float = 0.7,
                 consecutive: int = 2) -> int | None:  # fmt: skip
    """Index of the reading at which the rule fires (``consecutive`` in a row at or above
    ``threshold``), or None."""
    streak = 0
    for i, c in enumerate(readings):
        streak = streak + 1 if c >= threshold else 0
        if streak >= consecutive:
            return i
    return None


def switch_scores(subtasks: Sequence[SubtaskReadings], *, completion_filter: str = "none",
                  threshold: float = 0.7, consecutive: int = 2) -> dict[str, float]:  # fmt: skip
    """Precision, recall and the counts of the rule on the (filtered) readings."""
    if completion_filter not in COMPLETION_FILTERS:
        raise choice_error("completion_filter", completion_filter, COMPLETION_FILTERS)
    correct = early = missed = 0
    for s in subtasks:
        i = first_switch(filtered(s.completion, completion_filter), threshold=threshold,
                         consecutive=consecutive)  # fmt: skip
        if i is None:
            missed += 1
        elif i >= s.window_start:
            correct += 1
        else:
            early += 1
    fired = correct + early
    return {"subtasks": float(len(subtasks)), "correct": float(correct), "early": float(early),
            "missed": float(missed), "precision": correct / fired if fired else 0.0,
            "recall": correct / len(subtasks) if subtasks else 0.0}  # fmt: skip
