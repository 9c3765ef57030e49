"""Evaluation splits: episode specifications kept in the repository as JSON data files.

A split (``examples/splits/<name>.json``) is a list of :class:`EpisodeSpec`: the layout, the
instruction as an ordered subtask registry, the success predicate and a fixed seed. The
success predicate is a conjunction of :class:`Condition` s over the simulator's subtask
predicates (:meth:`examples.sim.TabletopSim.subtask_done`); a condition with
``holds=False`` must *not* hold, which is how "doing the whole task counts as failure" is
written for the decomposition episodes of the ``task`` split.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from examples.tasks import Layout, SubtaskSpec, Task
from rrs.core.errors import ConfigError, DatasetError, choice_error

SCHEMA_VERSION = 1
SPLIT_NAMES: tuple[str, ...] = ("id", "object", "layout", "task")
SPLIT_DIR = Path(__file__).resolve().parent.parent / "splits"
_ACTION_TYPES = ("grasp", "release", "close")


@dataclass(frozen=True)
class Condition:
    """One term of a success predicate.

    Attributes:
        action_type: ``"release"`` or ``"close"`` (or ``"grasp"``: the object is held).
        target: Plate, ``"drawer"`` or the grasped object.
        obj: The object placed, for ``release``.
        holds: Whether the effect must hold (``True``) or must not (``False``).
    """

    action_type: str
    target: str
    obj: str = ""
    holds: bool = True


@dataclass(frozen=True)
class EpisodeSpec:
    """One evaluation episode.

    Attributes:
        id: Unique name within the split, e.g. ``"object-03"``.
        kind: What makes it out of distribution (``"id"``, ``"unseen_position"``, ...).
        seed: Fixed seed of the episode: its layout draw and the policy's flow noise.
        family: Task family the episode comes from (or ``"composition"``).
        instruction: Human-readable instruction.
        registry: The ordered subtasks the runner is given.
        success: The success predicate (all conditions at once).
        layout: Object and plate placements.
        max_env_steps: Action budget of a rollout (20 Hz steps).
        demo_frames: Length of the scripted demonstrator's solution, frames.
    """

    id: str
    kind: str
    seed: int
    family: str
    instruction: str
    registry: tuple[SubtaskSpec, ...]
    success: tuple[Condition, ...]
    layout: Layout
    max_env_steps: int
    demo_frames: int

    @property
    def task(self) -> Task:
        """The registry as a :class:`~examples.tasks.Task` the demonstrator can run."""
        return Task(self.family, self.instruction, self.registry)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dictionary (tuples become lists)."""
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EpisodeSpec:
        """Inverse of :meth:`to_dict`; raises :class:`DatasetError` on a malformed entry."""
        try:
            lay = d["layout"]
            layout = Layout(
                objects={k: (float(v[0]), float(v[1]), float(v[2]))
                         for k, v in lay["objects"].items()},
                plates={k: (float(v[0]), float(v[1])) for k, v in lay["plates"].items()},
            )  # fmt: skip
            spec = cls(
                id=str(d["id"]), kind=str(d["kind"]), seed=int(d["seed"]),
                family=str(d["family"]), instruction=str(d["instruction"]),
                registry=tuple(SubtaskSpec(**s) for s in d["registry"]),
                success=tuple(Condition(**c) for c in d["success"]), layout=layout,
                max_env_steps=int(d["max_env_steps"]), demo_frames=int(d["demo_frames"]),
            )  # fmt: skip
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise DatasetError(f"malformed episode specification {d.get('id', '?')!r}: "
                               f"{exc!r}") from exc  # fmt: skip
        _check_episode(spec)
        return spec


@dataclass(frozen=True)
class Split:
    """A named list of episodes."""

    name: str
    description: str
    episodes: tuple[EpisodeSpec, ...]

    def to_json(self) -> str:
        """The split file's text."""
        data = {"schema_version": SCHEMA_VERSION, "name": self.name,
                "description": self.description,
                "episodes": [e.to_dict() for e in self.episodes]}  # fmt: skip
        return json.dumps(data, indent=1) + "\n"

    def repeated(self, times: int) -> Split:
        """Each episode ``times`` times in a row: the same layout and registry, the flow
        noise seeded ``seed + r * REPEAT_SEED_STRIDE`` (ids ``<id>/r<r>`` for r >= 1), so a
        small split (e.g. an overfit check on 4 layouts) gives more than 4 rollouts."""
        if times < 1:
            raise ConfigError(f"repeats={times}: must be at least 1")
        eps = tuple(e if r == 0 else replace(e, id=f"{e.id}/r{r}",
                                             seed=e.seed + r * REPEAT_SEED_STRIDE)
                    for e in self.episodes for r in range(times))  # fmt: skip
        return Split(self.name, self.description, eps)


#: Seed offset between repeats of one episode (:meth:`Split.repeated`).
REPEAT_SEED_STRIDE = 100_003


def _check_episode(spec: EpisodeSpec) -> None:
    types = [s.action_type for s in spec.registry] + [c.action_type for c in spec.success]
    for action_type in types:
        if action_type not in _ACTION_TYPES:
            raise choice_error("action_type", action_type, _ACTION_TYPES)
    if not spec.registry or not spec.success:
        raise DatasetError(f"episode {spec.id!r}: registry and success must not be empty")
    if spec.max_env_steps < 1:
        raise DatasetError(f"episode {spec.id!r}: max_env_steps={spec.max_env_steps} < 1")


def split_path(name: str) -> Path:
    """The file of a split name, or ``name`` itself when it is a JSON file or a dataset."""
    if name in SPLIT_NAMES:
        return SPLIT_DIR / f"{name}.json"
    path = Path(name)
    if path.suffix == ".json" and path.is_file():
        return path
    if path.is_dir() and (path / "meta" / "rain").is_dir():
        return path
    raise choice_error("split", name, SPLIT_NAMES + ("<split.json>", "<demo dataset dir>"))


def load_split(name: str) -> Split:
    """Read a split by name (``id``, ``object``, ``layout``, ``task``), JSON path, or the
    directory of a ``rrs demo-data`` dataset (its own training episodes)."""
    path = split_path(name)
    if path.is_dir():
        from examples.evaluation.train_split import split_from_dataset

        return split_from_dataset(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DatasetError(f"cannot read split file {path}: {exc}") from exc
    if data.get("schema_version") != SCHEMA_VERSION:
        raise DatasetError(f"{path}: schema_version {data.get('schema_version')!r}, "
                           f"expected {SCHEMA_VERSION}")  # fmt: skip
    episodes = tuple(EpisodeSpec.from_dict(e) for e in data["episodes"])
    ids = [e.id for e in episodes]
    if len(set(ids)) != len(ids):
        raise DatasetError(f"{path}: duplicate episode ids")
    return Split(str(data["name"]), str(data.get("description", "")), episodes)


def check_split_names(names: list[str] | tuple[str, ...]) -> tuple[str, ...]:
    """Validate a list of split names (``"all"`` expands to every split)."""
    if not names:
        raise ConfigError("give at least one split")
    out: list[str] = []
    for n in names:
        out.extend(SPLIT_NAMES if n == "all" else [n])
    for n in out:
        split_path(n)
    return tuple(out)
