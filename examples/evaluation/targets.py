"""Where a subtask's interaction happens in the tabletop scene: the privileged target.

The point the scripted demonstrator (:mod:`examples.demonstrator`) moves the TCP to at a
subtask's interaction, and so the last waypoint of its plan labels: used by the retarget
probe (the new target's point) and, for a policy trained with
``model.privileged_target``, as that input in open- and closed-loop evaluation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from examples import scene
from examples.demonstrator import GRASP_Z_MAX, PUSH_STANDOFF, PUSH_Z, RELEASE_DROP
from examples.sim import TabletopSim
from rrs.core.errors import choice_error

ACTION_TYPES = ("grasp", "release", "close")


def held_object(sim: TabletopSim) -> str:
    """The object in the hand ("" if none)."""
    return next((o.name for o in scene.OBJECTS if sim.is_held(o.name)), "")


def interaction_point(sim: TabletopSim, action_type: str, target: str,
                      held: str = "") -> NDArray[np.float64]:  # fmt: skip
    """TCP position (3,) m, base frame, at the interaction of ``action_type`` on ``target``.

    Args:
        sim: The scene in its current state.
        action_type: ``"grasp"``, ``"release"`` or ``"close"``.
        target: Object to grasp, plate to release on, or the drawer.
        held: For a release, the object carried (default: the one in the hand now; with
            none in the hand, an object GRASP_Z_MAX below the TCP is assumed).
    """
    if action_type == "grasp":
        p = sim.body_pos(target)
        return np.array([p[0], p[1], min(scene.object_spec(target).half_height, GRASP_Z_MAX)])
    if action_type == "release":
        obj = held or held_object(sim)
        below = (sim.ee_pose()[0][2] - (sim.body_pos(obj)[2] - scene.object_spec(obj).half_height)
                 if obj else GRASP_Z_MAX)  # fmt: skip
        x, y = sim.body_pos(target)[:2]
        return np.array([x, y, 2 * scene.PLATE_HALF_HEIGHT + below + RELEASE_DROP])
    if action_type == "close":
        return np.array([scene.drawer_front_x(0.0) - PUSH_STANDOFF, scene.CABINET_POS[1],
                         PUSH_Z])  # fmt: skip
    raise choice_error("action_type", action_type, ACTION_TYPES)
