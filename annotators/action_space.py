"""The dataset's action space, detected from its features or given, never assumed.

Precedence: the value the user gives (``--action-space``), then the one ``meta/rain``
records, then the ``action`` feature's component names: names that match the robot's
joints (:func:`rrs.core.joint_names.match_joints`) are joint-absolute (a ``lerobot-record``
dataset: ``shoulder_pan.pos`` ... ``gripper.pos``); six delta names plus a gripper
(``dx dy dz drx dry drz gripper`` and the like) are EE-delta (LIBERO scales, -1 open /
+1 closed). Anything else is an error saying what to pass.

A joint-absolute action space takes its gripper open/closed values from the robot (the
leader's gripper is in the follower's units); its arm units and names are the robot
entry's (``joint_units``, ``joint_features``).
"""

from __future__ import annotations

from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import DatasetError, RainError, choice_error
from rrs.core.joint_names import match_joints
from rrs.core.robots import RobotSpec

ACTION_SPACES = ("ee_delta", "joint_absolute")
_DELTA_NAMES = (
    ("dx", "dy", "dz", "drx", "dry", "drz"),
    ("x", "y", "z", "rx", "ry", "rz"),
    ("x", "y", "z", "roll", "pitch", "yaw"),
    ("delta_x", "delta_y", "delta_z", "delta_rx", "delta_ry", "delta_rz"),
)


def joint_action_space(robot: RobotSpec) -> ActionSpace:
    """The joint-absolute action space of ``robot`` (gripper values in its units)."""
    return ActionSpace(kind="joint_absolute", pos_scale=1.0, rot_scale=1.0,
                       gripper_open=robot.gripper_open, gripper_closed=robot.gripper_closed,
                       frame=robot.base_frame or "base")  # fmt: skip


def _looks_ee_delta(names: list[str] | None, dim: int) -> bool:
    if not names or dim != 7:
        return False
    head = tuple(n.lower() for n in names[:6])
    return head in _DELTA_NAMES


def detect_action_space(
    *,
    given: str | None,
    recorded: ActionSpace | None,
    names: list[str] | None,
    dim: int,
    robot: RobotSpec | None,
) -> ActionSpace:
    """The action space of a dataset's ``action`` feature.

    Args:
        given: ``"ee_delta"`` / ``"joint_absolute"`` from the user, or ``None``.
        recorded: The action space ``meta/rain`` records (``None``: no ``meta/rain``).
        names: Component names of ``action`` (lerobot ``names``), or ``None``.
        dim: Number of ``action`` components.
        robot: The robot (needed for joint-absolute).

    Raises:
        ConfigError: ``given`` is not an action space.
        DatasetError: Nothing tells the action space, or ``given`` contradicts the
            feature (joint-absolute actions whose names do not match the robot's joints).
    """
    if given is not None and given not in ACTION_SPACES:
        raise choice_error("--action-space", given, ACTION_SPACES)
    if given is None and recorded is not None:
        return recorded
    if given == "ee_delta":
        if dim != 7:
            raise DatasetError(
                f"--action-space ee_delta needs 7 action components; action has {dim}"
            )
        return ActionSpace()
    joint_error: RainError | None = None
    if robot is not None and names:
        try:
            match_joints(robot, names, feature="action", require_gripper=True)
            if dim == robot.n_arm + 1:
                return joint_action_space(robot)
        except DatasetError as exc:
            joint_error = exc
    if given == "joint_absolute":
        if robot is None:
            raise DatasetError("--action-space joint_absolute needs the robot: pass --robot")
        if joint_error is not None:
            raise joint_error
        raise DatasetError(
            f"--action-space joint_absolute: action has {dim} components, the robot "
            f"{robot.name!r} has {robot.n_arm} arm joints + a gripper"
        )
    if _looks_ee_delta(names, dim):
        return ActionSpace()
    raise DatasetError(
        f"cannot tell the action space of `action` ({dim} components, names {names}): "
        f"its names match neither the robot's joints "
        f"{list(robot.joint_features) + [robot.gripper_feature] if robot else '(no --robot)'} "
        "nor EE-delta names (dx dy dz drx dry drz gripper). Pass --action-space "
        "ee_delta|joint_absolute (and --robot for joint-absolute)"
    )
