"""``--policy mask-servo``: a scripted stand-in for a RAIN policy that goes where its mask is.

A randomly initialised (or briefly trained) checkpoint does not follow its target mask, so
it cannot show that the dashboard's click-to-act reaches the policy. :class:`MaskServo`
satisfies the runner's ``Predictor`` protocol (:class:`rain_model.runner.Predictor`) and
does the one thing a policy that reads its mask must do: it moves the TCP toward the
object under the mask. It is honest about what it sees: the target is the 3-D point
where the ray through the mask's centroid, in a camera fixed to the base (its intrinsics
and extrinsics, :func:`examples.cameras.camera_calibration`), meets the plane
``z = plane_z`` (object height above the table); the TCP is the forward kinematics of
``observation.state``. It answers with a chunk of EE deltas (LIBERO's convention) toward a
point ``hover`` above the target, at most ``speed`` per step, the gripper open, a plan of
8 waypoints ending at the target, and completion 0 (it never declares a subtask done: a
person switches with the dashboard's buttons). Without a mask it holds still.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.cameras import pixel_ray
from dataset_tools.rain_meta import ActionSpace
from rain_model.policy import PolicyOutput
from rrs.core.errors import ConfigError
from rrs.core.robot import RobotModel


@dataclass(frozen=True)
class ServoConfig:
    """Settings of :class:`MaskServo`.

    Attributes:
        plane_z: Height of the targeted point above the table, m.
        hover: Height above the target the TCP goes to, m.
        speed: Largest TCP motion per step, m.
        horizon: Actions per chunk.
        waypoints: Plan waypoints.
    """

    plane_z: float = 0.02
    hover: float = 0.06
    speed: float = 0.01
    horizon: int = 16
    waypoints: int = 8


def mask_point(mask: NDArray[Any], calib: Mapping[str, Any], plane_z: float
               ) -> NDArray[np.float64] | None:  # fmt: skip
    """The point (3,) m on ``z = plane_z`` under the mask's centroid; ``None`` for no mask."""
    ys, xs = np.nonzero(np.asarray(mask) > 0.5)
    if len(xs) == 0:
        return None
    origin, d = pixel_ray(dict(calib), xs.mean() + 0.5, ys.mean() + 0.5)
    if abs(d[2]) < 1e-9:
        return None
    s = (plane_z - origin[2]) / d[2]
    return origin + s * d if s > 0 else None


class MaskServo:
    """Moves the TCP toward the object of its target mask (module docstring).

    Args:
        calibration: Camera name -> calibration (``examples.cameras.camera_calibration``);
            only cameras mounted on the base are used.
        kinematics: The arm (joint state in rad, the first ``nq`` values of the state).
        space: The EE-delta action space of the actions.
        config: Servo settings.
    """

    needs_target_point = False

    def __init__(self, calibration: Mapping[str, Mapping[str, Any]], kinematics: RobotModel,
                 space: ActionSpace | None = None,
                 config: ServoConfig | None = None) -> None:  # fmt: skip
        self.space, self.config = space or ActionSpace(), config or ServoConfig()
        if self.space.kind != "ee_delta":
            raise ConfigError("the mask-servo stand-in drives EE-delta actions (--robot panda)")
        self.views = [v for v, c in calibration.items() if c.get("mount") == "base"]
        if not self.views:
            raise ConfigError(f"no camera fixed to the base in {sorted(calibration)}")
        self.calibration, self.kinematics = dict(calibration), kinematics
        self.last_target: NDArray[np.float64] | None = None

    def target(self, masks: Mapping[str, Any] | None) -> NDArray[np.float64] | None:
        """The targeted point (3,), m, from the first base camera with a mask."""
        for v in self.views:
            if masks and v in masks:
                p = mask_point(masks[v], self.calibration[v], self.config.plane_z)
                if p is not None:
                    return p
        return None

    def predict(self, observation: Mapping[str, Any], action_type: str | int,
                masks: Mapping[str, Any] | None = None) -> PolicyOutput:  # fmt: skip
        """A chunk (horizon, 7) toward the target, its plan (8, 3) and completion 0."""
        c = self.config
        q = np.asarray(observation["observation.state"], float)[: self.kinematics.nq]
        tcp = self.kinematics.fk(q)[0]
        point = self.last_target = self.target(masks)
        chunk = np.zeros((c.horizon, 7))
        chunk[:, 6] = self.space.gripper_open
        if point is None:
            return PolicyOutput(chunk, np.repeat(tcp[None], c.waypoints, 0), 0.0, 0.0, 0.0)
        goal, pos = point + [0.0, 0.0, c.hover], tcp.copy()
        for k in range(c.horizon):
            step = goal - pos
            n = float(np.linalg.norm(step))
            step = step * (c.speed / n) if n > c.speed else step
            chunk[k, :3] = step / self.space.pos_scale
            pos = pos + step
        plan = tcp + np.linspace(0, 1, c.waypoints + 1)[1:, None] * (point - tcp)
        return PolicyOutput(chunk, plan, 0.0, float(np.linalg.norm(point - tcp)), 0.0)

    def progress(self, observation: Mapping[str, Any], action_type: str | int,
                 masks: Mapping[str, Any] | None = None) -> float:  # fmt: skip
        """Completion: always 0 (module docstring)."""
        return 0.0
