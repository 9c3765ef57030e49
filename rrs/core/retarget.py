"""Retarget a reference interaction to a new approach state (Eq. 7-10), EE-delta actions.

1. junction k* on the reference (:func:`rrs.core.junction.select_junction`);
2. approach geometry x0 -> r_{k*}: Hermite (``rrs``) or straight line (``linear``), N + 1
   waypoints; the geometric path of Eq. 10 is ``[C(u_0..u_N), r_{k*+1}, ..., r_{M-1}]``;
3. TOPP-RA timing of the exact approach curve at the reference's fps (the N + 1
   waypoints are the geometric path of Eq. 10, not the timing's input), start speed the current
   velocity along the approach, end speed the reference's speed at k*; when that cannot be
   timed under the limits, the next admissible junctions by S_k are tried
   (``config.junction_tries``), so k* is the best admissible point with a feasible approach;
4. orientation slerped from the current one to the reference's at k*, by the curve
   parameter u of each timed sample; gripper held at the current command;
5. approach actions from the timed samples, then the reference's recorded actions
   ``a_{k*}..a_{M-1}`` unchanged, except the gripper channel while the hand holds an object
   (:mod:`rrs.core.gripper_hold`: never a release before the label set's own interaction).
   Positions/orientations follow the same frames.

Joint-absolute retargeting is :func:`rrs.core.retarget_joint.retarget_joint`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from rrs.core.actions import ActionSpaceLike, ee_delta_actions
from rrs.core.errors import ConfigError
from rrs.core.gripper_hold import hold_gripper
from rrs.core.hermite import HermiteCurve, LineCurve, hermite_approach, linear_approach
from rrs.core.junction import JunctionResult, ranked_junctions, select_junction
from rrs.core.limits import cartesian_limits_from_demos
from rrs.core.orientation import slerp
from rrs.core.retarget_types import (
    DEFAULT_RETARGET,
    ApproachMethod,
    ApproachState,
    Reference,
    RetargetConfig,
    RetargetResult,
    RetargetStatus,
)
from rrs.core.timing import CartesianLimits, time_cartesian_curve

__all__ = [
    "approach_curve",
    "approach_geometry",
    "reference_speed",
    "retarget_ee",
    "reused_actions",
]


def reference_speed(positions: NDArray[np.float64], k: int, fps: float) -> float:
    """Central-difference speed |r_{k+1} - r_{k-1}| fps / 2 of a trajectory at k, units/s."""
    p = np.asarray(positions, dtype=float)
    return float(np.linalg.norm(p[k + 1] - p[k - 1]) * fps / 2.0)


def approach_geometry(
    reference: Reference, state: ApproachState, config: RetargetConfig
) -> tuple[JunctionResult, NDArray[np.float64] | None]:
    """The junction and the approach waypoints C(u_i) (N + 1, 3), or None without one."""
    junction = select_junction(
        reference.positions,
        state.position,
        d_max=config.d_max,
        theta_max=config.theta_max,
        interaction_index=reference.interaction_index,
    )
    if not junction.ok:
        return junction, None
    return junction, approach_waypoints(state, junction, config)


def approach_waypoints(
    state: ApproachState, junction: JunctionResult, config: RetargetConfig
) -> NDArray[np.float64]:
    """The approach waypoints C(u_i) (N + 1, 3) to an OK junction."""
    if config.method is ApproachMethod.RRS:
        return hermite_approach(state.position, junction.point, junction.tangent, config.n_steps)
    return linear_approach(state.position, junction.point, config.n_steps)


def reused_actions(
    approach: NDArray[np.float64], reference: Reference, state: ApproachState, k: int
) -> NDArray[np.float64]:
    """Approach actions (T, A), then the reference's a_{k*}..a_{M-1}, gripper reconciled.

    While the hand holds an object, the gripper channel keeps the held command until the
    reference's interaction (:func:`rrs.core.gripper_hold.hold_gripper`).
    """
    actions = np.vstack([approach, reference.actions[k:]])
    return hold_gripper(
        actions,
        holding=state.holding,
        held_command=state.gripper,
        action_type=reference.action_type,
        interaction_step=len(approach) + reference.interaction_index - k,
    ).actions


def _start_speed(state: ApproachState, waypoints: NDArray[np.float64]) -> float:
    direction = waypoints[1] - waypoints[0]
    norm = float(np.linalg.norm(direction))
    if norm < 1e-12:
        return 0.0
    return max(0.0, float(state.velocity @ direction) / norm)


def approach_curve(
    state: ApproachState, junction: JunctionResult, method: ApproachMethod
) -> HermiteCurve | LineCurve:
    """The analytic approach curve on u in [0, 1] that TOPP-RA times."""
    if method is ApproachMethod.RRS:
        return HermiteCurve(state.position, junction.point, junction.tangent)
    return LineCurve(state.position, junction.point)


def retarget_ee(
    reference: Reference,
    state: ApproachState,
    *,
    space: ActionSpaceLike,
    config: RetargetConfig = DEFAULT_RETARGET,
) -> RetargetResult:
    """Retarget ``reference`` to start at ``state`` with EE-delta actions.

    Args:
        reference: The recorded interaction (EE poses and actions at its fps).
        state: The approach state at frame t (EE pose, velocity, gripper command).
        space: The dataset's action-space description (scales, gripper convention).
        config: Junction, approach, timing options; limits default to the 99th
            percentile of the reference's own speeds unless given.

    Returns:
        The :class:`RetargetResult`; failures are statuses with reasons.
    """
    if reference.actions.shape[1] != 7:
        raise ConfigError(f"EE-delta actions have 7 components, reference has "
                          f"{reference.actions.shape[1]}")  # fmt: skip
    junction, pts = approach_geometry(reference, state, config)
    if pts is None:
        return RetargetResult.failed(
            RetargetStatus.NO_JUNCTION, junction.reason, junction, method=config.method
        )
    limits = config.limits or cartesian_limits_from_demos(
        [reference.positions], reference.fps, percentile=config.percentile
    )
    tries = ranked_junctions(junction, reference.positions, config.junction_tries)
    return first_retarget(
        tries,
        lambda cand: _retarget_at(reference, state, cand, limits, space, config),
        retry=lambda res: res.status is RetargetStatus.TIMING_FAILED,
    )


def first_retarget(
    tries: list[JunctionResult],
    attempt: Callable[[JunctionResult], RetargetResult],
    *,
    retry: Callable[[RetargetResult], bool],
) -> RetargetResult:
    """The first of ``attempt(k)`` over the ranked junctions that ``retry`` does not reject.

    Args:
        tries: Admissible junctions, best (k*) first.
        attempt: Retargets through one junction.
        retry: Whether a result should make way for the next-best junction.

    Returns:
        The first accepted result; if none, k*'s failure, its reason saying how many
        runners-up were tried too.
    """
    failed: list[RetargetResult] = []
    for cand in tries:
        res = attempt(cand)
        if not retry(res):
            return res
        failed.append(res)
    first = failed[0]  # k*'s failure is the one reported
    if len(tries) > 1:
        why = f"{first.reason} (and at the {len(tries) - 1} next-best junctions)"
        return dataclasses.replace(first, reason=why)
    return first


def _retarget_at(
    reference: Reference,
    state: ApproachState,
    junction: JunctionResult,
    limits: CartesianLimits,
    space: ActionSpaceLike,
    config: RetargetConfig,
) -> RetargetResult:
    """The retarget through one junction (timing may fail)."""
    pts = approach_waypoints(state, junction, config)
    k = junction.index
    timed = time_cartesian_curve(
        approach_curve(state, junction, config.method),
        limits=limits,
        fps=reference.fps,
        start_speed=_start_speed(state, pts),
        end_speed=reference_speed(reference.positions, k, reference.fps),
        config=config.timing,
    )
    if not timed.ok:
        return RetargetResult.failed(
            RetargetStatus.TIMING_FAILED, timed.reason, junction, timed, config.method
        )
    quats = slerp(state.quat, reference.quats[k], timed.path_s)  # path_s is u
    quats[-1] = reference.quats[k]
    approach = timed.positions.copy()
    approach[0], approach[-1] = state.position, junction.point  # exact ends, not rounded C(u)
    conv = ee_delta_actions(approach, quats, state.gripper, space=space)
    return RetargetResult(
        status=RetargetStatus.OK,
        reason="",
        junction=junction,
        timing=timed,
        method=config.method,
        path=np.vstack([pts, reference.positions[k + 1 :]]),
        positions=np.vstack([approach, reference.positions[k + 1 :]]),
        quats=np.vstack([quats, reference.quats[k + 1 :]]),
        actions=reused_actions(conv.actions, reference, state, k),
        approach_steps=len(timed.times) - 1,
        saturation=conv.saturation,
    )
