"""One step of a task as a registry names it: the action, its target and the object carried.

The one subtask type of the toolkit's registries: the policy runner's subtask sequence
(:mod:`rain_model.runner`), the embedded tasks and the evaluation splits
(:mod:`examples.tasks`) all use it. A recorded subtask (with frames and ids) is
:class:`dataset_tools.rain_meta.Subtask`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["SubtaskSpec"]


@dataclass(frozen=True)
class SubtaskSpec:
    """One step of a task.

    Attributes:
        action_type: ``"grasp"``, ``"release"``, ``"close"``, ... (the dataset's vocabulary).
        target: What the interaction is directed at: the object to grasp, the place region
            (a plate or ``"drawer"``) to release on or in, the articulated object to close.
        obj: The object grasped or carried ("" for close, or when the registry does not
            say).
    """

    action_type: str
    target: str
    obj: str = ""
