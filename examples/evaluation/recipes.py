"""How each split's episodes are drawn: the training distribution and controlled shifts of it.

A recipe maps ``(rng, index)`` to a :class:`Draft` (or ``None`` when the draw breaks the
layout's clearances; the builder then draws again). Training layouts come from
:func:`examples.tasks.sample_layout`: objects and plates inside :data:`examples.tasks.REGION`,
the left plate at +y, the right plate at -y. The shifts:

- ``object``: the referred object on a spot outside every training range (closer to the
  robot, farther from it, or beyond the left edge), or swapped with another object.
- ``layout``: the plates on the opposite sides, or the target plate outside the region, and
  the unused objects put next to the targets as distractors.
- ``task``: decomposition (only the last constituent subtask(s) of a learned multi-subtask
  task; doing the earlier ones too is a failure) and composition (subtasks learned in
  different families chained).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from examples import scene
from examples.evaluation.splits import Condition
from examples.evaluation.success import conditions_for
from examples.tasks import FAMILIES, KEEP_OUT, Layout, SubtaskSpec, make_task, sample_layout

OBJECT_R, PLATE_R = 0.045, scene.PLATE_RADIUS + 0.01  # clearance radii, m (as sample_layout)
#: Spots no training layout uses (x range, y range), m: near the robot, far, beyond +y.
UNSEEN_ZONES = (((0.25, 0.30), (-0.15, 0.30)), ((0.64, 0.68), (-0.10, 0.30)),
                ((0.36, 0.58), (0.37, 0.41)))  # fmt: skip
TABLE = ((0.22, 0.72), (-0.30, 0.43))  # where anything may stand, m


@dataclass(frozen=True)
class Draft:
    """An episode before the demonstrator has checked it."""

    kind: str
    family: str
    instruction: str
    registry: tuple[SubtaskSpec, ...]
    success: tuple[Condition, ...]
    layout: Layout


def _w(name: str) -> str:
    return name.replace("_", " ")


def clear(layout: Layout) -> bool:
    """Items inside :data:`TABLE`, apart by their clearance radii, out of the cabinet's box."""
    items = [(x, y, OBJECT_R) for x, y, _ in layout.objects.values()]
    items += [(x, y, PLATE_R) for x, y in layout.plates.values()]
    for i, (x, y, r) in enumerate(items):
        if not (TABLE[0][0] <= x <= TABLE[0][1] and TABLE[1][0] <= y <= TABLE[1][1]):
            return False
        if x > KEEP_OUT[0] - r and y < KEEP_OUT[1] + r:
            return False
        if any(np.hypot(x - u, y - v) <= r + s for u, v, s in items[i + 1 :]):
            return False
    return True


def _move(layout: Layout, name: str, xy: tuple[float, float]) -> Layout:
    if name in layout.plates:
        return replace(layout, plates={**layout.plates, name: (float(xy[0]), float(xy[1]))})
    yaw = layout.objects[name][2]
    return replace(layout, objects={**layout.objects, name: (float(xy[0]), float(xy[1]), yaw)})


def _near(rng: np.random.Generator, centre: tuple[float, ...], lo: float, hi: float) -> tuple:
    a, r = rng.uniform(0, 2 * np.pi), rng.uniform(lo, hi)
    return centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)


def _draft(kind: str, task_family: str, rng: np.random.Generator) -> tuple[Draft, Layout]:
    task = make_task(task_family, rng)
    layout = sample_layout(rng)
    reg = task.subtasks
    return Draft(kind, task.family, task.instruction, reg, conditions_for(reg), layout), layout


def _distract(rng: np.random.Generator, d: Draft, layout: Layout) -> Layout:
    """Put every object the task does not use next to a target (object or plate)."""
    used = {s.obj for s in d.registry if s.obj}
    targets = [s.target for s in d.registry if s.action_type != "close" and s.target != "drawer"]
    for k, name in enumerate(o.name for o in scene.OBJECTS if o.name not in used):
        t = targets[k % len(targets)]
        c = layout.plates.get(t) or layout.objects[t][:2]
        lo = PLATE_R + OBJECT_R + 0.005 if t in layout.plates else 2 * OBJECT_R + 0.005
        layout = _move(layout, name, _near(rng, c, lo, lo + 0.03))
    return layout


def recipe_id(rng: np.random.Generator, i: int) -> Draft | None:
    return _draft("id", FAMILIES[i % len(FAMILIES)], rng)[0]


def recipe_object(rng: np.random.Generator, i: int) -> Draft | None:
    d, layout = _draft("unseen_position", FAMILIES[i % len(FAMILIES)], rng)
    obj = d.registry[0].target
    if i >= 4:
        other = str(rng.choice([o.name for o in scene.OBJECTS if o.name != obj]))
        a, b = layout.objects[obj][:2], layout.objects[other][:2]
        layout = _move(_move(layout, obj, b), other, a)
        return replace(d, kind="swap", layout=layout) if clear(layout) else None
    xs, ys = UNSEEN_ZONES[i % len(UNSEEN_ZONES)]
    layout = _move(layout, obj, (rng.uniform(*xs), rng.uniform(*ys)))
    return replace(d, layout=layout) if clear(layout) else None


def recipe_layout(rng: np.random.Generator, i: int) -> Draft | None:
    fam = ("place_one", "place_two")[i % 2] if i < 4 else FAMILIES[i % len(FAMILIES)]
    d, layout = _draft("distractors", fam, rng)
    if i < 2:  # plates on the opposite sides (left plate at -y, right plate at +y)
        left = (rng.uniform(0.34, 0.60), rng.uniform(-0.21, -0.10))
        right = (rng.uniform(0.34, 0.60), rng.uniform(0.10, 0.34))
        layout = _move(_move(layout, "left_plate", left), "right_plate", right)
        d = replace(d, kind="plates_swapped")
    elif i < 4:  # the first target plate outside the sampling region
        plate = next(s.target for s in d.registry if s.action_type == "release")
        layout = _move(layout, plate, (rng.uniform(0.66, 0.70), rng.uniform(-0.05, 0.30)))
        d = replace(d, kind="plate_outside")
    layout = _distract(rng, d, layout)
    return replace(d, layout=layout) if clear(layout) else None


def recipe_task(rng: np.random.Generator, i: int) -> Draft | None:
    names = [str(n) for n in rng.permutation([o.name for o in scene.OBJECTS])]
    plate = str(rng.choice(scene.PLATES))
    layout = sample_layout(rng)
    a, b = names[0], names[1]
    grasp = lambda o: SubtaskSpec("grasp", o, o)  # noqa: E731
    close = SubtaskSpec("close", "drawer")
    reg: tuple[SubtaskSpec, ...]
    cond: tuple[Condition, ...]
    if i in (0, 2):  # place_two without its first pick-and-place
        other = str(next(p for p in scene.PLATES if p != plate))
        reg = (grasp(b), SubtaskSpec("release", plate, b))
        cond = (Condition("release", plate, b), Condition("release", other, a, holds=False))
        text = f"place the {_w(b)} on the {_w(plate)}"
        return Draft("decomposition", "place_two", text, reg, cond, layout)
    if i == 1:  # drawer_store's last subtask alone: no object may be stored
        cond = (Condition("close", "drawer"),
                *(Condition("release", "drawer", o, holds=False) for o in names))  # fmt: skip
        return Draft("decomposition", "drawer_store", "close the drawer", (close,), cond, layout)
    if i in (3, 5):  # a plate placement (place_*) followed by a close (drawer_store)
        reg = (grasp(a), SubtaskSpec("release", plate, a), close)
        text = f"place the {_w(a)} on the {_w(plate)}, then close the drawer"
    else:  # a drawer store followed by a plate placement
        reg = (grasp(a), SubtaskSpec("release", "drawer", a), grasp(b),
               SubtaskSpec("release", plate, b))  # fmt: skip
        text = f"put the {_w(a)} in the drawer, then place the {_w(b)} on the {_w(plate)}"
    return Draft("composition", "composition", text, reg, conditions_for(reg), layout)


RECIPES: dict[str, Callable[[np.random.Generator, int], Draft | None]] = {
    "id": recipe_id, "object": recipe_object, "layout": recipe_layout, "task": recipe_task,
}  # fmt: skip
DESCRIPTIONS = {
    "id": "held-out layouts and tasks drawn exactly as the training demonstrations are",
    "object": "referred object on spots no demonstration used (near, far, beyond +y) or "
              "swapped with another object",
    "layout": "plates on the opposite sides or the target plate outside the sampling region, "
              "unused objects put next to the targets as distractors",
    "task": "decomposition (only the last part of a learned task; doing the earlier part too "
            "fails) and composition (subtasks from different families chained)",
}  # fmt: skip
