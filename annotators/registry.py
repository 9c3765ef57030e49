"""The task registry: the ordered subtasks of each task, as a robot's task registry lists them.

A registry file (YAML or JSON) maps task instructions to subtasks with action types and
target names, and says how to find boundaries that gripper events cannot see::

    version: 1
    action_types: [grasp, release, open, close]      # optional vocabulary
    tasks:
      - task: "put the {obj} in the drawer and close it"   # {name}: object, words -> a_b
        subtasks:
          - {action_type: grasp, target: "{obj}"}            # interaction: gripper close
          - {action_type: release, target: drawer}           # interaction: gripper open
          - action_type: close
            target: drawer
            interaction: {sim_joint: drawer_slide, below: 0.01}   # or: motion_stop
            end: hold_end                                    # or: episode_end
    boxes: []                                                # optional mask seeds

``{name}`` in a task matches a run of words; the words joined by ``_`` name an object
("blue block" -> ``blue_block``). Interaction rules: ``gripper`` (default for grasp and
release: the next close that holds / the next open), ``motion_stop`` (default otherwise:
the first hold of the arm after it moved), ``{sim_joint: J, below|above: X}`` (simulation
datasets: the first frame where joint J of ``label.sim_state`` crosses X). End rules:
``hold_end`` (last frame of the hold that follows the interaction) or ``episode_end``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from annotators.seeds import BoxSeed, parse_seeds
from rrs.core.errors import ConfigError, DatasetError, choice_error
from rrs.core.yaml_file import read_yaml

INTERACTIONS = ("gripper", "motion_stop", "sim_joint")
ENDS = ("hold_end", "episode_end")
GRIPPER_TYPES = ("grasp", "release")
_SUB_KEYS = {"action_type", "target", "held_object", "interaction", "end"}
_PLACEHOLDER = re.compile(r"\{(\w+)\}")


@dataclass(frozen=True)
class SubtaskRule:
    """One registry subtask (targets may hold ``{placeholders}`` until resolved).

    Attributes:
        action_type: Action type name.
        target: Target object name.
        held_object: Object held during the subtask (``None``: from the last grasp).
        interaction: ``gripper``, ``motion_stop`` or ``sim_joint``.
        sim_joint: Joint name for ``sim_joint``.
        below: ``sim_joint`` threshold: interaction when the joint is <= this.
        above: ``sim_joint`` threshold: interaction when the joint is >= this.
        end: ``hold_end`` or ``episode_end``.
    """

    action_type: str
    target: str
    held_object: str | None = None
    interaction: str = "gripper"
    sim_joint: str | None = None
    below: float | None = None
    above: float | None = None
    end: str = "hold_end"

    def fill(self, values: dict[str, str]) -> SubtaskRule:
        """The rule with ``{placeholders}`` replaced."""

        def sub(s: str | None) -> str | None:
            return None if s is None else _PLACEHOLDER.sub(lambda m: values[m.group(1)], s)

        return SubtaskRule(
            self.action_type,
            sub(self.target) or "",
            sub(self.held_object),
            self.interaction,
            self.sim_joint,
            self.below,
            self.above,
            self.end,
        )


@dataclass(frozen=True)
class TaskEntry:
    """A task pattern and its subtasks."""

    pattern: str
    subtasks: tuple[SubtaskRule, ...]

    def match(self, text: str) -> dict[str, str] | None:
        """Placeholder values (object names) if ``text`` matches the pattern, else ``None``."""
        parts = _PLACEHOLDER.split(self.pattern)
        regex = "".join(
            re.escape(p) if i % 2 == 0 else f"(?P<{p}>.+?)" for i, p in enumerate(parts)
        )
        m = re.fullmatch(regex, text.strip())
        if m is None:
            return None
        return {k: "_".join(v.split()) for k, v in m.groupdict().items()}


@dataclass(frozen=True)
class TaskRegistry:
    """A parsed registry; ``source`` (file or preset name) appears in error messages."""

    tasks: tuple[TaskEntry, ...]
    action_types: tuple[str, ...] | None = None
    boxes: tuple[BoxSeed, ...] = ()
    source: str = "<registry>"

    def resolve(self, text: str, *, episode: int) -> tuple[SubtaskRule, ...]:
        """The concrete subtasks of an episode whose task is ``text``."""
        for entry in self.tasks:
            values = entry.match(text)
            if values is not None:
                return tuple(r.fill(values) for r in entry.subtasks)
        raise DatasetError(
            f"episode {episode}: task {text!r} matches no task of {self.source}; "
            f"its tasks: {[t.pattern for t in self.tasks]}"
        )

    def check_names(self, objects: Iterable[str], action_types: Iterable[str]) -> None:
        """Raise :class:`ConfigError` if a literal target or action type does not exist."""
        objs, types = sorted(set(objects)), list(action_types)
        for entry in self.tasks:
            for i, r in enumerate(entry.subtasks):
                where = f"{self.source}: task {entry.pattern!r} subtask {i}"
                if r.action_type not in types:
                    raise choice_error(f"{where}: action_type", r.action_type, types)
                for name in (r.target, r.held_object):
                    if name and not _PLACEHOLDER.search(name) and objs and name not in objs:
                        raise ConfigError(
                            f"{where}: object {name!r} does not exist; known objects: {objs}"
                        )


def _rule(row: Any, where: str) -> SubtaskRule:
    if not isinstance(row, dict) or not {"action_type", "target"} <= set(row) <= _SUB_KEYS:
        raise ConfigError(f"{where}: needs action_type and target, may have {sorted(_SUB_KEYS)}")
    atype = str(row["action_type"])
    inter = row.get("interaction", "gripper" if atype in GRIPPER_TYPES else "motion_stop")
    kw: dict[str, Any] = {}
    if isinstance(inter, dict):
        if "sim_joint" not in inter or len(set(inter) & {"below", "above"}) != 1:
            raise ConfigError(
                f"{where}: interaction mapping needs sim_joint and one of below/above"
            )
        kw = {
            "sim_joint": str(inter["sim_joint"]),
            "below": inter.get("below"),
            "above": inter.get("above"),
        }
        inter = "sim_joint"
    if inter not in INTERACTIONS:
        raise choice_error(f"{where}: interaction", inter, INTERACTIONS)
    if inter == "gripper" and atype not in GRIPPER_TYPES:
        raise ConfigError(f"{where}: interaction 'gripper' only works for {GRIPPER_TYPES}")
    end = str(row.get("end", "hold_end"))
    if end not in ENDS:
        raise choice_error(f"{where}: end", end, ENDS)
    held = row.get("held_object")
    return SubtaskRule(
        atype, str(row["target"]), None if held is None else str(held), inter, end=end, **kw
    )


def registry_from_dict(data: Any, *, source: str) -> TaskRegistry:
    """Parse the registry mapping ``data`` (see the module docstring)."""
    if not isinstance(data, dict) or not isinstance(data.get("tasks"), list):
        raise ConfigError(f"{source}: a registry is a mapping with a 'tasks' list")
    unknown = set(data) - {"version", "action_types", "tasks", "boxes"}
    if unknown:
        raise ConfigError(f"{source}: unknown registry keys {sorted(unknown)}")
    tasks = []
    for i, t in enumerate(data["tasks"]):
        if not isinstance(t, dict) or "task" not in t or not isinstance(t.get("subtasks"), list):
            raise ConfigError(f"{source}: tasks[{i}] needs 'task' and a 'subtasks' list")
        rules = tuple(
            _rule(r, f"{source}: tasks[{i}].subtasks[{j}]") for j, r in enumerate(t["subtasks"])
        )
        tasks.append(TaskEntry(str(t["task"]), rules))
    types = data.get("action_types")
    return TaskRegistry(
        tuple(tasks),
        None if types is None else tuple(map(str, types)),
        parse_seeds(data.get("boxes"), where=source),
        source,
    )


def _pick_place(obj: str, place: str) -> list[dict[str, str]]:
    return [{"action_type": "grasp", "target": obj}, {"action_type": "release", "target": place}]


#: Named registries. ``tabletop``: the embedded MuJoCo demo's three task families.
PRESETS: dict[str, dict[str, Any]] = {
    "tabletop": {
        "version": 1,
        "tasks": [
            {
                "task": "place the {a} on the {p}, then the {b} on the {q}",
                "subtasks": _pick_place("{a}", "{p}") + _pick_place("{b}", "{q}"),
            },
            {"task": "place the {obj} on the {place}", "subtasks": _pick_place("{obj}", "{place}")},
            {
                "task": "put the {obj} in the drawer and close it",
                "subtasks": [
                    *_pick_place("{obj}", "drawer"),
                    {
                        "action_type": "close",
                        "target": "drawer",
                        "interaction": {"sim_joint": "drawer_slide", "below": 0.01},
                    },
                ],
            },
        ],
    },
}


def load_registry(spec: str | Path) -> TaskRegistry:
    """A preset by name (:data:`PRESETS`) or a registry file."""
    if str(spec) in PRESETS:
        return registry_from_dict(PRESETS[str(spec)], source=f"registry preset {spec!r}")
    if not Path(spec).is_file():
        raise ConfigError(
            f"registry {spec!r} is neither a file nor a preset; presets: {sorted(PRESETS)}"
        )
    return registry_from_dict(read_yaml(spec), source=str(spec))
