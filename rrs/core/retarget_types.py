"""Inputs, options and result of retargeting (shared by the EE and joint variants)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from rrs.core.actions import Saturation
from rrs.core.errors import ConfigError
from rrs.core.ik import IKConfig
from rrs.core.junction import JunctionResult
from rrs.core.timing import CartesianLimits, JointLimitsVA, TimedPath, TimingConfig


class ApproachMethod(enum.Enum):
    """Approach geometry: RRS's tangent Hermite, or the ablation's straight line."""

    RRS = "rrs"
    LINEAR = "linear"


class RetargetStatus(enum.Enum):
    """Outcome of a retarget."""

    OK = "ok"
    NO_JUNCTION = "no_junction"
    TIMING_FAILED = "timing_failed"
    IK_FAILED = "ik_failed"


@dataclass(frozen=True)
class Reference:
    """A recorded successful interaction, sampled at ``fps``.

    Attributes:
        positions: EE positions r_0..r_{M-1}, shape (M, 3), m, base frame.
        quats: EE orientations, shape (M, 4), (x, y, z, w), base frame.
        actions: Recorded actions, shape (M, A); a_k drives frame k to k + 1.
        fps: Sampling rate, Hz.
        interaction_index: Index of the interaction frame within the reference.
        joints: Recorded joints, shape (M, n), rad (needed for joint-absolute).
        action_type: The subtask's action type (``"release"`` decides how the gripper is
            reconciled while holding, :mod:`rrs.core.gripper_hold`); "" when unknown.
    """

    positions: NDArray[np.float64]
    quats: NDArray[np.float64]
    actions: NDArray[np.float64]
    fps: float
    interaction_index: int
    joints: NDArray[np.float64] | None = None
    action_type: str = ""

    def __post_init__(self) -> None:
        m = len(self.positions)
        ok = np.shape(self.positions) == (m, 3) and np.shape(self.quats) == (m, 4)
        ok = ok and np.ndim(self.actions) == 2 and len(self.actions) == m and self.fps > 0
        if not ok or (self.joints is not None and (np.ndim(self.joints) != 2
                                                   or len(self.joints) != m)):  # fmt: skip
            raise ConfigError("Reference: positions (M, 3), quats (M, 4), actions (M, A), "
                              "joints (M, n) and fps > 0 expected")  # fmt: skip
        if not 0 <= self.interaction_index < m:
            raise ConfigError(f"interaction_index {self.interaction_index} outside 0..{m - 1}")


@dataclass(frozen=True)
class ApproachState:
    """The robot at frame t, where the synthesised approach starts.

    Attributes:
        position: EE position x0, shape (3,), m.
        quat: EE orientation, shape (4,), (x, y, z, w).
        gripper: Gripper action value held during the approach (dataset convention).
        velocity: EE linear velocity, shape (3,), m/s (its component along the approach
            start is the start speed).
        joints: Joints, shape (n,), rad (needed for joint-absolute).
        joint_velocity: Joint velocity, shape (n,), rad/s.
        holding: Whether the hand holds an object (then ``gripper`` is the closed command
            and the reused reference never releases before its interaction).
    """

    position: NDArray[np.float64]
    quat: NDArray[np.float64]
    gripper: float
    velocity: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    joints: NDArray[np.float64] | None = None
    joint_velocity: NDArray[np.float64] | None = None
    holding: bool = False


@dataclass(frozen=True)
class RetargetConfig:
    """Options of a retarget.

    Attributes:
        d_max: Junction proximity radius and score normaliser, m.
        theta_max: Junction directional-alignment angle, rad.
        n_steps: N_app, approach waypoints - 1.
        method: Approach geometry.
        limits: Cartesian limits; None: the reference's own ``percentile`` speeds.
        joint_limits: Joint limits; None: the robot's limits.
        percentile: Percentile for data-derived limits.
        timing: TOPP-RA grid and dense-check options.
        ik: IK options (joint-absolute).
        max_joint_step: Largest joint change between approach waypoints, rad.
        junction_tries: How many admissible junctions, best S_k first, are tried when the
            approach to a better one cannot be timed under the limits (1: k* only).
        joint_junction_tries: The same for a joint-absolute retarget, where IK and joint
            timing rule out far more junctions (a short arm cannot reach the reference's
            joint speed at a junction close to where it starts from rest).
        joint_junction_spacing: Frames between the junctions a joint retarget tries
            (neighbours fail alike; 1: every admissible k in turn).
        joint_blend: EE path length before the junction over which a joint-absolute
            approach is blended onto the recorded commands' joint tangent, m (0: off).
        joint_blend_tolerance: Largest distance of the blended approach's EE from the
            Cartesian approach, m; the blend is shortened until it holds
            (:func:`rrs.core.joint_approach.joint_approach`). None: no bound.
    """

    d_max: float = 0.3
    theta_max: float = np.pi / 3
    n_steps: int = 20
    method: ApproachMethod = ApproachMethod.RRS
    limits: CartesianLimits | None = None
    joint_limits: JointLimitsVA | None = None
    percentile: float = 99.0
    timing: TimingConfig = TimingConfig()
    ik: IKConfig = IKConfig()
    max_joint_step: float = 0.5
    junction_tries: int = 3
    joint_junction_tries: int = 4
    joint_junction_spacing: int = 8
    joint_blend: float = 0.05
    joint_blend_tolerance: float | None = 0.003


#: The default options (RRS approach).
DEFAULT_RETARGET = RetargetConfig()

#: Named presets: the method and its ablation.
RETARGET_PRESETS: dict[str, RetargetConfig] = {
    "rrs": RetargetConfig(),
    # the ablation's straight line does not end along the reference, so a joint blend onto
    # the reference's tangent would leave it by first order (IK residual); it keeps its kink
    "linear": RetargetConfig(method=ApproachMethod.LINEAR, joint_blend=0.0),
}


@dataclass(frozen=True)
class RetargetResult:
    """A synthesised trajectory: the approach, then the reference after the junction.

    Attributes:
        status: Outcome; the arrays are empty unless OK.
        reason: Why it failed ("" when OK).
        junction: The junction selection.
        timing: The approach timing (None when no junction).
        method: The approach method used.
        path: Geometric path of Eq. 10, shape (N + 1 + M - k* - 1, 3), m.
        positions: Timed EE positions: the approach at fps then r_{k*+1..M-1}, (L, 3).
        quats: Matching orientations, shape (L, 4), (x, y, z, w).
        actions: Approach actions then the reference's a_{k*}..a_{M-1}, shape (L, A).
        approach_steps: T, the number of approach actions (positions[T] = r_{k*}).
        saturation: Saturation of the approach's EE-delta actions (None for joints).
        joints: Joint positions matching ``positions`` (joint-absolute only), (L, n).
    """

    status: RetargetStatus
    reason: str
    junction: JunctionResult
    timing: TimedPath | None
    method: ApproachMethod
    path: NDArray[np.float64]
    positions: NDArray[np.float64]
    quats: NDArray[np.float64]
    actions: NDArray[np.float64]
    approach_steps: int
    saturation: Saturation | None = None
    joints: NDArray[np.float64] | None = None

    @property
    def ok(self) -> bool:
        """Whether the retarget succeeded."""
        return self.status is RetargetStatus.OK

    @classmethod
    def failed(cls, status: RetargetStatus, reason: str, junction: JunctionResult,
               timing: TimedPath | None = None,
               method: ApproachMethod = ApproachMethod.RRS) -> RetargetResult:  # fmt: skip
        """A failed result with empty arrays."""
        e3, e4 = np.zeros((0, 3)), np.zeros((0, 4))
        return cls(status, reason, junction, timing, method, e3, e3, e4, np.zeros((0, 0)), 0)
