"""``--robot`` and its options, written one way for every command that needs kinematics.

``--robot`` takes a preset name (``panda``, ``so101``), a URDF path (then ``--ee-frame``;
``--joints`` default to the URDF's movable joints but ``--gripper-joint``) or a robot file
(JSON/YAML with :class:`rrs.core.robots.RobotSpec` fields). The other options override single
fields of whichever it names. ``--action-space`` says how ``action`` is to be read where
the dataset does not record it.
"""

from __future__ import annotations

import argparse
from typing import Any

ACTION_SPACES = ("ee_delta", "joint_absolute")
JOINT_UNITS = ("rad", "deg", "range_m100_100")


def add_robot_options(parser: argparse.ArgumentParser, *, action_space: bool = True) -> None:
    """Add ``--robot`` and its field options (and ``--action-space`` unless told not to)."""
    g = parser.add_argument_group("robot (default: the dataset's meta/rain robot entry, "
                                  "else lerobot's robot_type)")  # fmt: skip
    g.add_argument(
        "--robot",
        metavar="NAME|URDF|FILE",
        help="preset (panda, so101), URDF path, or robot file (.json/.yaml)",
    )
    g.add_argument("--ee-frame", help="EE frame of the URDF (a link or fixed joint)")
    g.add_argument(
        "--joints",
        nargs="+",
        metavar="JOINT",
        help="URDF names of the arm joints (matched to state/action names JOINT or JOINT.pos)",
    )
    g.add_argument(
        "--joint-features",
        nargs="+",
        metavar="NAME",
        help="the dataset's component names of the arm joints, in --joints order",
    )
    g.add_argument(
        "--joint-units",
        choices=JOINT_UNITS,
        help="units of the arm joints in the dataset (lerobot use_degrees: deg)",
    )
    g.add_argument(
        "--calibration",
        metavar="JSON",
        help="lerobot calibration file, for joints in the -100..100 range",
    )
    g.add_argument("--gripper-joint", help="URDF joint of the gripper")
    g.add_argument(
        "--gripper-feature",
        metavar="NAME",
        help="the dataset's component name of the gripper (e.g. gripper.pos)",
    )
    g.add_argument(
        "--gripper-open",
        type=float,
        metavar="VALUE",
        help="gripper value when fully open, in the dataset's units",
    )
    g.add_argument(
        "--gripper-closed",
        type=float,
        metavar="VALUE",
        help="gripper value when fully closed, in the dataset's units",
    )
    if action_space:
        g.add_argument("--action-space", choices=ACTION_SPACES,
                       help="how `action` is read (default: meta/rain, else detected from "
                            "the action names)")  # fmt: skip


def robot_from_args(args: argparse.Namespace) -> Any:
    """The :class:`rrs.core.robots.RobotSpec` the options name, or ``None`` without ``--robot``.

    Raises:
        ConfigError: Field options without ``--robot``, or anything
            :func:`rrs.core.robots.resolve_robot` refuses.
    """
    from rrs.core.errors import ConfigError
    from rrs.core.robots import resolve_robot

    fields = {
        "ee_frame": args.ee_frame,
        "arm_joints": tuple(args.joints) if args.joints else None,
        "joint_features": tuple(args.joint_features) if args.joint_features else None,
        "joint_units": args.joint_units,
        "calibration": args.calibration,
        "gripper_joint": args.gripper_joint,
        "gripper_feature": args.gripper_feature,
        "gripper_open": args.gripper_open,
        "gripper_closed": args.gripper_closed,
    }
    if args.robot is None:
        given = sorted(f"--{k.replace('_', '-')}" for k, v in fields.items() if v is not None)
        if given:
            raise ConfigError(f"{', '.join(given)} need --robot (a preset, URDF or robot file)")
        return None
    return resolve_robot(args.robot, **fields)
