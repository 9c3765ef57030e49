"""The open-loop probe of what retargeting teaches: condition on a *different* valid target.

On held-out demonstrated frames (a split's episodes, solved by the scripted demonstrator),
every ``stride``-th frame of a grasp or release subtask is restored and rendered, and the
policy is queried with the action type and the masks of another target that is valid in
that state (the hand-state rule of docs/method.md): with an empty hand, grasp of each
other object; holding an object, release onto each other plate. Measured per query:

- ``new_error_m``: |plan[-1] - p_new|, p_new the interaction point the demonstrator would use
  for the new target (grasp: the object's (x, y) at the grasp height; release: the plate's
  (x, y) at the release height of the held object);
- ``orig_error_m``: |plan[-1] - p_orig|, the current subtask's own interaction point;
- ``closer``: whether the plan ends closer to the new target than to the original;
- ``completion``: the Progress Head's completion (retarget labels are 0 at every frame).

A policy that only replays the demonstrated routine keeps aiming at p_orig (closer = 0); one
that learned target-conditioned interaction from retarget labels aims at p_new.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from examples import scene
from examples.demonstrator import Demonstrator
from examples.evaluation.open_loop import demonstrations
from examples.evaluation.splits import Split
from examples.evaluation.targets import interaction_point
from examples.sim import CAMERAS, TabletopSim
from rain_model.configuration_rain import PRIVILEGED_TARGET
from rrs.core.errors import ConfigError

if TYPE_CHECKING:
    from rain_model.policy import RainPolicy

IMAGE_PREFIX = "observation.images."


@dataclass(frozen=True)
class ProbeSample:
    """One retargeted query: the rendered frame, the new target and both interaction points."""

    episode: str
    action_type: str
    target: str
    observation: dict[str, Any]
    masks: dict[str, NDArray[np.float32]]
    new_point: NDArray[np.float64]
    orig_point: NDArray[np.float64]


@dataclass(frozen=True)
class ProbeResult:
    """Means over a split's probe samples (metres; fractions in [0, 1]).

    ``by_action`` holds the same means per action type of the retargeted query (grasp of
    another object, release onto another plate), with the query count as ``samples``.
    """

    split: str
    samples: int
    new_error_m: float
    orig_error_m: float
    closer_fraction: float
    completion: float
    by_action: dict[str, dict[str, float]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"samples": self.samples, "new_error_m": self.new_error_m,
                "orig_error_m": self.orig_error_m, "closer_fraction": self.closer_fraction,
                "completion": self.completion, "by_action": self.by_action}  # fmt: skip


Alternative = tuple[str, str, NDArray[np.float64]]  # action type, target, interaction point


def _alternatives(sim: TabletopSim, action_type: str, target: str, held: str,
                  layout_objects: Sequence[str]) -> list[Alternative]:  # fmt: skip
    if action_type == "grasp":
        return [("grasp", o, interaction_point(sim, "grasp", o))
                for o in layout_objects if o != target]
    if action_type == "release" and held:
        return [("release", p, interaction_point(sim, "release", p, held))
                for p in scene.PLATES if p != target]
    return []


def collect_probe_samples(split: Split, *, sim: TabletopSim, views: Sequence[str] = CAMERAS,
                          render_size: int = 64, stride: int = 8) -> list[ProbeSample]:  # fmt: skip
    """Demonstrate every episode of ``split``; one sample per frame and alternative target."""
    if stride < 1:
        raise ConfigError(f"stride={stride}: must be >= 1")
    demo = Demonstrator(sim, render_size=None)
    out: list[ProbeSample] = []
    for spec, ep in demonstrations(split, demo):
        for rec in ep.subtasks:
            p_orig = demo.robot.fk(ep.frames[rec.interaction_frame].state[:7].astype(float))[0]
            held = rec.held_object or (rec.spec.obj if rec.spec.action_type == "release" else "")
            for t in range(rec.start, rec.interaction_frame + 1, stride):
                sim.set_state(ep.frames[t].sim_state)
                alts = _alternatives(sim, rec.spec.action_type, rec.spec.target, held,
                                     list(spec.layout.objects))  # fmt: skip
                if not alts:
                    continue
                obs: dict[str, Any] = {"observation.state": ep.frames[t].state}
                ids = {}
                for v in views:
                    frame = sim.render(v, render_size)
                    obs[IMAGE_PREFIX + v], ids[v] = frame.rgb, frame.instances
                for action_type, target, p_new in alts:
                    tid = scene.INSTANCE_IDS[target]
                    masks = {v: (m == tid).astype(np.float32) for v, m in ids.items()}
                    if not any(m.any() for m in masks.values()):
                        continue  # not visible in any view: not a valid target
                    out.append(ProbeSample(spec.id, action_type, target, obs, masks, p_new,
                                           np.asarray(p_orig, float)))  # fmt: skip
    return out


def probe(policy: RainPolicy, split: str, samples: Sequence[ProbeSample], *,
          seed: int = 0) -> ProbeResult:  # fmt: skip
    """Query ``policy`` on every probe sample; the means of :class:`ProbeResult`."""
    if not samples:
        raise ConfigError(f"split {split!r}: no probe samples")
    new, orig, comp = [], [], []
    for s in samples:
        obs = {**s.observation, PRIVILEGED_TARGET: s.new_point}  # read if trained so
        out = policy.predict(obs, s.action_type, s.masks, seed=seed)
        new.append(float(np.linalg.norm(out.plan[-1] - s.new_point)))
        orig.append(float(np.linalg.norm(out.plan[-1] - s.orig_point)))
        comp.append(out.completion)
    n, o = np.array(new), np.array(orig)
    kinds = np.array([s.action_type for s in samples])
    by_action = {str(k): {"samples": int((kinds == k).sum()),
                          "new_error_m": float(n[kinds == k].mean()),
                          "closer_fraction": float((n < o)[kinds == k].mean())}
                 for k in sorted(set(kinds.tolist()))}  # fmt: skip
    return ProbeResult(split, len(samples), float(n.mean()), float(o.mean()),
                       float((n < o).mean()), float(np.mean(comp)), by_action)  # fmt: skip


def probe_markdown(results: dict[str, dict[str, dict[str, Any]]]) -> str:
    """A Markdown table of the probe entries of ``rrs eval`` results (``""`` if none)."""
    rows = [(v, s, r["probe"]) for v, per in results.items() for s, r in per.items()
            if "probe" in r]  # fmt: skip
    if not rows:
        return ""
    head = ("Retarget probe (plan end vs the interaction point of another valid target):\n\n"
            "| variant | split | queries | to new target (cm) | to original (cm) | "
            "closer to new | completion |\n|---|---|---|---|---|---|---|")  # fmt: skip
    body = [f"| {v} | {s} | {p['samples']} | {100 * p['new_error_m']:.1f} | "
            f"{100 * p['orig_error_m']:.1f} | {100 * p['closer_fraction']:.0f} % | "
            f"{p['completion']:.2f} |" for v, s, p in rows]  # fmt: skip
    return "\n".join([head, *body])
