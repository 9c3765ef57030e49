"""Box seeds: a target given as a bounding box in one frame of one camera view.

A seed starts the OpenCV (or plug-in) mask tracker for datasets that carry no simulator
segmentation. Seeds come from the task registry's ``boxes`` list or from a file of the
same form (YAML or JSON)::

    boxes:
      - {episode: 0, view: agentview, frame: 0, object: red_cube, box: [20, 30, 34, 41]}

``box`` is ``[x0, y0, x1, y1]`` in pixels of the stored image, x to the right, y down,
``x1``/``y1`` exclusive.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rrs.core.errors import ConfigError
from rrs.core.yaml_file import read_yaml

_KEYS = {"episode", "view", "frame", "object", "box"}


@dataclass(frozen=True)
class BoxSeed:
    """One seed box.

    Attributes:
        episode: Episode index.
        view: Camera name (``observation.images.<view>``).
        frame: Episode-local frame the box is drawn in.
        object: Object name (an entry of ``meta/rain`` objects).
        box: ``(x0, y0, x1, y1)`` pixels, exclusive upper corner.
    """

    episode: int
    view: str
    frame: int
    object: str
    box: tuple[int, int, int, int]

    def check_inside(self, height: int, width: int, *, where: str) -> None:
        """Raise :class:`ConfigError` unless the box is a non-empty part of the image."""
        x0, y0, x1, y1 = self.box
        if not (0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height):
            raise ConfigError(
                f"{where}: box {list(self.box)} of {self.object!r} (episode "
                f"{self.episode}, {self.view}) is not inside the {width}x{height} "
                "image"
            )


def parse_seeds(rows: Any, *, where: str) -> tuple[BoxSeed, ...]:
    """Seeds from a list of mappings (the ``boxes`` entry of a file)."""
    if rows is None:
        return ()
    if not isinstance(rows, list):
        raise ConfigError(f"{where}: 'boxes' must be a list")
    seeds = []
    for i, row in enumerate(rows):
        if not isinstance(row, dict) or set(row) != _KEYS:
            raise ConfigError(f"{where}: boxes[{i}] must have exactly the keys {sorted(_KEYS)}")
        box = row["box"]
        if not (isinstance(box, list) and len(box) == 4 and all(isinstance(v, int) for v in box)):
            raise ConfigError(f"{where}: boxes[{i}].box must be 4 integers [x0, y0, x1, y1]")
        seeds.append(
            BoxSeed(
                episode=int(row["episode"]),
                view=str(row["view"]),
                frame=int(row["frame"]),
                object=str(row["object"]),
                box=(box[0], box[1], box[2], box[3]),
            )
        )
    return tuple(seeds)


def load_seeds(path: str | Path) -> tuple[BoxSeed, ...]:
    """Seeds from a file with a top-level ``boxes`` list."""
    data = read_yaml(path)
    if not isinstance(data, dict) or "boxes" not in data:
        raise ConfigError(f"{path}: expected a mapping with a 'boxes' list")
    return parse_seeds(data["boxes"], where=str(path))
