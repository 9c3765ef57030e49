"""A dataset's own episodes as an evaluation split (the overfit check and the oracle).

``make demo`` / ``rrs demo-data`` record each episode's layout, family and instruction under
``meta/rain`` (``extra.episodes``) and the subtask table; from them every training episode
becomes an :class:`~examples.evaluation.splits.EpisodeSpec` of kind ``"train"`` with the
registry of its subtasks, the success predicate of that registry and an action budget of
1.4 x its demonstrated length (as the shipped splits). A layout recorded several times
(``rrs demo-data --noisy-copies``) is one episode of the split, its clean copy.
"""

from __future__ import annotations

import math
from pathlib import Path

from dataset_tools.rain_meta import read_rain_meta
from examples.evaluation.splits import EpisodeSpec, Split
from examples.evaluation.success import conditions_for
from examples.tasks import Layout, SubtaskSpec
from rrs.core.errors import DatasetError

BUDGET_FACTOR = 1.4


def is_dataset_dir(path: str | Path) -> bool:
    """Whether ``path`` is a directory holding ``meta/rain``."""
    p = Path(path)
    return p.is_dir() and (p / "meta" / "rain").is_dir()


def split_from_dataset(root: str | Path, *, episodes: int | None = None) -> Split:
    """The (first ``episodes``) recorded episodes of the simulator dataset ``root``."""
    root = Path(root)
    meta = read_rain_meta(root)
    recorded = meta.extra.get("episodes")
    if not recorded:
        raise DatasetError(
            f"{root}: meta/rain has no recorded episode layouts "
            "(extra.episodes); only rrs demo-data datasets replay as a split"
        )
    unique = [rec for rec in recorded if int(rec.get("copy", 0)) == 0]
    out = []
    for rec in unique[:episodes] if episodes else unique:
        i = int(rec["episode"])
        subtasks = meta.episode_subtasks(i)
        if not subtasks:
            raise DatasetError(f"{root}: episode {i} has no subtasks in meta/rain")
        registry = tuple(SubtaskSpec(s.action_type, s.target, s.held_object or
                                     (s.target if s.action_type == "grasp" else ""))
                         for s in subtasks)  # fmt: skip
        lay = rec["layout"]
        layout = Layout(
            objects={k: (float(v[0]), float(v[1]), float(v[2])) for k, v in lay["objects"].items()},
            plates={k: (float(v[0]), float(v[1])) for k, v in lay["plates"].items()},
        )
        frames = subtasks[-1].end + 1
        out.append(EpisodeSpec(id=f"train-{i:02d}", kind="train", seed=i, family=rec["family"],
                               instruction=rec["instruction"], registry=registry,
                               success=conditions_for(registry), layout=layout,
                               max_env_steps=8 * math.ceil(BUDGET_FACTOR * frames / 8),
                               demo_frames=frames))  # fmt: skip
    return Split(root.name, f"the recorded episodes of {root.name}", tuple(out))
