"""``rrs validate --realism N``: how close a label set's path is to the scripted operator's.

A label-level comparison of approach methods (``rrs`` against ``linear``) that needs no
training. For ``N`` accepted label sets of a Panda tabletop dataset (it keeps
``label.sim_state`` and the candidate report), drawn round robin over action types as the
physics-replay sample is:

1. restore ``label.sim_state`` of the label set's frame t;
2. the scripted demonstrator (:meth:`examples.demonstrator.Demonstrator.perform`) does the
   label set's subtask from there (its action type, target and held object) as it does in a
   demonstration;
3. its TCP path from t to its interaction is compared with the label set's path: the EE
   position at t followed by the label set's plan (``label.rrs.plan``, the EE at evenly
   spaced times up to the interaction point).

Per label set:

- **mean / max distance**: both paths resampled at :data:`PATH_SAMPLES` points evenly
  spaced in arc length, the mean and largest distance between matching points (the
  geometry, timing aside), m;
- **end error**: distance between the two interaction points, m;
- **duration ratio**: the label set's frames to its interaction over the demonstrator's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.columns import read_columns
from examples.demonstrator import Demonstrator
from examples.motions import MotionError
from examples.replay_scene import open_scene
from examples.tasks import SubtaskSpec
from rrs.core.errors import DatasetError, RainError
from validators.label_sets import LabelSetRef, label_sets
from validators.loading import DatasetView, load_view
from validators.validate import replay_sample

PATH_SAMPLES = 50


@dataclass(frozen=True)
class RealismSample:
    """One label set against the demonstrator (distances in m; ``error`` set if it failed)."""

    label: str
    method: str
    action_type: str
    target: str
    mean_m: float = float("nan")
    max_m: float = float("nan")
    end_m: float = float("nan")
    duration_ratio: float = float("nan")
    error: str = ""


def resample(path: NDArray[np.float64], n: int = PATH_SAMPLES) -> NDArray[np.float64]:
    """``n`` points of the polyline ``path`` (P, 3) evenly spaced in arc length."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    if s[-1] <= 0:
        return np.repeat(path[:1], n, axis=0)
    u = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(u, s, path[:, k]) for k in range(3)], axis=1)


def compare_paths(label: NDArray[np.float64], demo: NDArray[np.float64]) -> tuple[float, float]:
    """Mean and max distance (m) of two paths (P, 3), (Q, 3) matched by arc length."""
    d = np.linalg.norm(resample(label) - resample(demo), axis=1)
    return float(d.mean()), float(d.max())


def _sample_one(view: DatasetView, demo: Demonstrator, s: LabelSetRef,
                states: NDArray[np.float64]) -> RealismSample:  # fmt: skip
    ref, kind = s.reference, s.reference.action_type
    spec = SubtaskSpec(kind, ref.target, s.held_object)
    try:
        frames, inter = demo.perform(spec, np.asarray(states[s.row], np.float64))
    except (MotionError, RainError) as exc:
        return RealismSample(s.label, s.method, kind, ref.target, error=str(exc))
    tcp = np.array([demo.robot.fk(f.state[:7].astype(np.float64))[0] for f in frames])
    start = view.columns[schema.EE_POSE][s.row, :3].astype(np.float64)
    plan = view.columns[schema.RRS_PLAN][s.row, s.slot].astype(np.float64)  # (N, 3)
    mean, peak = compare_paths(np.vstack([start, plan]), tcp[: inter + 1])
    return RealismSample(s.label, s.method, kind, ref.target, mean, peak,
                         float(np.linalg.norm(plan[-1] - tcp[inter])),
                         s.interaction_step / max(inter, 1))  # fmt: skip


def realism(root: str | Path, n: int, *, seed: int = 0) -> list[RealismSample]:
    """Compare ``n`` label sets of the dataset at ``root`` with the scripted demonstrator.

    Raises:
        DatasetError: Not a Panda tabletop dataset with label sets, a report and
            ``label.sim_state``; the message says what is missing.
    """
    view = load_view(root)
    robot = (view.meta.robot or {}).get("name", "panda")
    if robot != "panda":
        raise DatasetError(f"{root}: --realism runs the Panda tabletop demonstrator; this "
                           f"dataset's robot is {robot!r}")  # fmt: skip
    if not view.has_rrs or view.report is None:
        raise DatasetError(f"{root}: no label sets (label.rrs.*) or candidate report: "
                           "pass the output of rrs augment")  # fmt: skip
    if schema.SIM_STATE not in view.info.features:
        raise DatasetError(f"{root}: no {schema.SIM_STATE}: --realism restores the simulator "
                           "state of each label set's frame (a simulator dataset)")  # fmt: skip
    states = read_columns(view.root, [schema.SIM_STATE], [])[schema.SIM_STATE]
    chosen = replay_sample(list(label_sets(view)), n, seed)
    with open_scene(view.root, view.meta.action_space) as scene:
        demo = Demonstrator(scene.sim, render_size=None)
        return [_sample_one(view, demo, s, states) for s in chosen]


def realism_table(samples: Sequence[RealismSample]) -> dict[str, dict[str, float]]:
    """Mean (and standard error) of each figure per method, action type and both."""
    groups: dict[str, list[RealismSample]] = {}
    for r in samples:
        for key in (f"method={r.method}", f"action_type={r.action_type}",
                    f"method={r.method} action_type={r.action_type}"):  # fmt: skip
            groups.setdefault(key, []).append(r)
    out: dict[str, dict[str, float]] = {}
    for key, rows in sorted(groups.items()):
        ok = [r for r in rows if not r.error]
        row: dict[str, float] = {"samples": float(len(rows)), "failed": float(len(rows) - len(ok))}
        for name in ("mean_m", "max_m", "end_m", "duration_ratio"):
            v = np.array([getattr(r, name) for r in ok])
            row[name] = float(v.mean()) if len(v) else float("nan")
            row[name + "_se"] = float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else 0.0
        out[key] = row
    return out


def realism_markdown(table: dict[str, dict[str, float]]) -> str:
    """The table of :func:`realism_table` as Markdown (cm, mean ± standard error)."""
    lines = ["| group | label sets | failed | mean (cm) | max (cm) | end (cm) | duration ratio |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for key, r in table.items():
        cm = [f"{100 * r[k]:.1f} ± {100 * r[k + '_se']:.1f}" for k in ("mean_m", "max_m", "end_m")]
        ratio = f"{r['duration_ratio']:.2f} ± {r['duration_ratio_se']:.2f}"
        lines.append(f"| {key} | {int(r['samples'])} | {int(r['failed'])} | "
                     f"{' | '.join(cm)} | {ratio} |")  # fmt: skip
    return "\n".join(lines)
