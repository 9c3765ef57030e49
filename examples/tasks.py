"""Task families of the embedded default and per-episode layouts sampled from a seed.

A task family is an ordered list of subtasks (action type, target, object involved); a
:class:`Layout` places the objects and plates for one episode. The cabinet stays put.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dataset_tools.subtask_spec import SubtaskSpec
from examples import scene
from rrs.core.errors import RainError, choice_error


@dataclass(frozen=True)
class Task:
    """A concrete task for one episode: its instruction and its subtasks."""

    family: str
    instruction: str
    subtasks: tuple[SubtaskSpec, ...]


@dataclass(frozen=True)
class Layout:
    """Per-episode placements (m, rad).

    Attributes:
        objects: ``name -> (x, y, yaw)`` of each graspable object.
        plates: ``name -> (x, y)`` of each plate.
    """

    objects: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    plates: dict[str, tuple[float, float]] = field(default_factory=dict)


def _words(name: str) -> str:
    return name.replace("_", " ")


def _pick_place(obj: str, region: str) -> tuple[SubtaskSpec, SubtaskSpec]:
    return SubtaskSpec("grasp", obj, obj), SubtaskSpec("release", region, obj)


FAMILIES: tuple[str, ...] = ("place_one", "place_two", "drawer_store")


def make_task(family: str, rng: np.random.Generator) -> Task:
    """Draw a task of ``family`` (objects and regions chosen by ``rng``)."""
    names = [o.name for o in scene.OBJECTS]
    if family == "place_one":
        obj, plate = str(rng.choice(names)), str(rng.choice(scene.PLATES))
        text = f"place the {_words(obj)} on the {_words(plate)}"
        return Task(family, text, _pick_place(obj, plate))
    if family == "place_two":
        a, b = (str(n) for n in rng.choice(names, size=2, replace=False))
        p1, p2 = (str(p) for p in rng.permutation(scene.PLATES))
        text = (f"place the {_words(a)} on the {_words(p1)}, "
                f"then the {_words(b)} on the {_words(p2)}")
        return Task(family, text, _pick_place(a, p1) + _pick_place(b, p2))
    if family == "drawer_store":
        obj = str(rng.choice(names))
        text = f"put the {_words(obj)} in the drawer and close it"
        return Task(family, text, (*_pick_place(obj, "drawer"), SubtaskSpec("close", "drawer")))
    raise choice_error("family", family, FAMILIES)


#: Sampling region of objects and plates on the table (x, y ranges, m).
REGION = ((0.32, 0.62), (-0.25, 0.36))
#: Objects stay further from the cabinet: the open hand is 0.2 m wide.
OBJECT_MIN_Y = -0.20
#: Keep-out box in front of the open drawer and cabinet (x_min, y_max).
KEEP_OUT = (0.28, -0.30)


def sample_layout(rng: np.random.Generator, *, max_tries: int = 1000) -> Layout:
    """Rejection-sample non-overlapping placements of every object and plate."""
    placed: list[tuple[float, float, float]] = []  # (x, y, clearance radius)

    def draw(radius: float, ys: tuple[float, float] = REGION[1]) -> tuple[float, float]:
        for _ in range(max_tries):
            x = float(rng.uniform(*REGION[0]))
            y = float(rng.uniform(*ys))
            if x > KEEP_OUT[0] - radius and y < KEEP_OUT[1] + radius:
                continue
            if all(np.hypot(x - px, y - py) > radius + pr for px, py, pr in placed):
                placed.append((x, y, radius))
                return x, y
        raise RainError("could not place every item; the sampling region is too small")

    # The left plate lies on the robot's left (+y), the right plate on its right (-y).
    plates = {
        "left_plate": draw(scene.PLATE_RADIUS + 0.01, (0.08, REGION[1][1])),
        "right_plate": draw(scene.PLATE_RADIUS + 0.01, (REGION[1][0], -0.08)),
    }
    objects = {}
    for obj in scene.OBJECTS:
        x, y = draw(0.045, (OBJECT_MIN_Y, REGION[1][1]))
        objects[obj.name] = (x, y, float(rng.uniform(-np.pi / 4, np.pi / 4)))
    return Layout(objects=objects, plates=plates)
