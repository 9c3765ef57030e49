"""Build the split files: draw each episode by its recipe and keep it only if it is fair.

Episode ``i`` of split ``s`` is drawn from ``SeedSequence([BASE_SEED, s, i, attempt])`` (the
demo dataset uses ``[seed, i, attempt]`` with small seeds, so no layout is shared with it).
An attempt is kept when the scripted demonstrator solves its registry and, in the final
state, the episode's success predicate (including its forbidden effects) holds; its action
budget is 1.4 times the demonstrator's length. Run ``python -m examples.evaluation.builder``
to rewrite ``examples/splits/*.json``; the result depends only on the code and the seeds.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from examples.demonstrator import Demonstrator, DemoStatus
from examples.evaluation.recipes import DESCRIPTIONS, RECIPES, Draft
from examples.evaluation.splits import SPLIT_DIR, SPLIT_NAMES, EpisodeSpec, Split
from examples.evaluation.success import Outcome, judge
from examples.sim import TabletopSim
from examples.tasks import Task
from rrs.core.errors import RainError

BASE_SEED = 8_000
EPISODES_PER_SPLIT = 6
BUDGET_FACTOR = 1.4


def _seed(split: str, i: int, attempt: int) -> int:
    ss = np.random.SeedSequence([BASE_SEED, SPLIT_NAMES.index(split), i, attempt])
    return int(ss.generate_state(1)[0])


def solves(demo: Demonstrator, draft: Draft | EpisodeSpec) -> int | None:
    """Frames the demonstrator needs for the episode, or ``None`` if it is not solved fairly."""
    ep = demo.run(Task(draft.family, draft.instruction, draft.registry), draft.layout)
    if ep.status is not DemoStatus.SUCCESS:
        return None
    return len(ep.frames) if judge(demo.sim, draft.success) is Outcome.SUCCESS else None


def build_split(name: str, demo: Demonstrator, *, episodes: int = EPISODES_PER_SPLIT,
                max_attempts: int = 20) -> Split:  # fmt: skip
    """Draw ``episodes`` fair episodes of split ``name``."""
    recipe, out = RECIPES[name], []
    for i in range(episodes):
        for attempt in range(max_attempts):
            seed = _seed(name, i, attempt)
            draft = recipe(np.random.default_rng(seed), i)
            frames = None if draft is None else solves(demo, draft)
            if draft is not None and frames is not None:
                break
        else:
            raise RainError(f"split {name!r} episode {i}: no fair draw in {max_attempts} tries")
        budget = 8 * math.ceil(BUDGET_FACTOR * frames / 8)
        out.append(EpisodeSpec(id=f"{name}-{i:02d}", kind=draft.kind, seed=seed,
                               family=draft.family, instruction=draft.instruction,
                               registry=draft.registry, success=draft.success,
                               layout=draft.layout, max_env_steps=budget,
                               demo_frames=frames))  # fmt: skip
    return Split(name, DESCRIPTIONS[name], tuple(out))


def main(argv: Sequence[str] | None = None) -> int:
    """Write the split files (default: all four into ``examples/splits``)."""
    p = argparse.ArgumentParser(prog="python -m examples.evaluation.builder")
    p.add_argument("--splits", nargs="+", default=list(SPLIT_NAMES), choices=SPLIT_NAMES)
    p.add_argument("--episodes", type=int, default=EPISODES_PER_SPLIT)
    p.add_argument("--out", default=str(SPLIT_DIR))
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with TabletopSim() as sim:
        demo = Demonstrator(sim, render_size=None)
        for name in args.splits:
            split = build_split(name, demo, episodes=args.episodes)
            (out / f"{name}.json").write_text(split.to_json())
            kinds = sorted({e.kind for e in split.episodes})
            print(f"{name}: {len(split.episodes)} episodes ({', '.join(kinds)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
