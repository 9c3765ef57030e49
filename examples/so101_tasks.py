"""Per-episode layouts of the SO-101 tabletop: objects and plates inside the arm's reach.

Tasks are the Panda tabletop's (:func:`examples.tasks.make_task`, same object and plate
names) without the drawer: families ``place_one`` and ``place_two``. Placements are drawn
in polar coordinates about the base, radius :data:`RADIUS` and azimuth :data:`AZIMUTH`,
where top-down grasps with the 5-joint arm are exact.
"""

from __future__ import annotations

import numpy as np

from examples import so101_scene as so
from examples.tasks import Layout
from rrs.core.errors import RainError

FAMILIES: tuple[str, ...] = ("place_one", "place_two")
RADIUS = (0.14, 0.24)  # m from the base axis
AZIMUTH = (-1.0, 1.0)  # rad about +x
PLATE_AZIMUTH = 0.35  # rad: left plate at azimuth > this, right plate at < -this


def sample_layout(rng: np.random.Generator, *, max_tries: int = 1000) -> Layout:
    """Rejection-sample non-overlapping placements of every object and plate."""
    placed: list[tuple[float, float, float]] = []  # (x, y, clearance radius)

    def draw(clearance: float, azimuth: tuple[float, float]) -> tuple[float, float]:
        for _ in range(max_tries):
            r, a = float(rng.uniform(*RADIUS)), float(rng.uniform(*azimuth))
            x, y = r * np.cos(a), r * np.sin(a)
            if all(np.hypot(x - px, y - py) > clearance + pr for px, py, pr in placed):
                placed.append((x, y, clearance))
                return float(x), float(y)
        raise RainError("could not place every item; the SO-101 sampling region is too small")

    plates = {
        "left_plate": draw(so.PLATE_RADIUS + 0.01, (PLATE_AZIMUTH, AZIMUTH[1])),
        "right_plate": draw(so.PLATE_RADIUS + 0.01, (AZIMUTH[0], -PLATE_AZIMUTH)),
    }
    objects = {}
    for obj in so.OBJECTS:
        x, y = draw(0.035, AZIMUTH)
        objects[obj.name] = (x, y, float(rng.uniform(-np.pi / 4, np.pi / 4)))
    return Layout(objects=objects, plates=plates)
