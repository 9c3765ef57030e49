"""A serial arm's kinematics as arrays, for the compiled IK (:func:`rrs.core.ik_steps.solve`).

Read once from the pinocchio model: per joint its placement in the parent joint's frame,
its kind and axis (revolute or prismatic, one degree of freedom), and the EE frame's
placement in the last joint's frame. Forward kinematics is then the product

    T_ee(q) = prod_i (P_i M_i(q_i)) E,   M_i: rotation about / translation along axis_i,

and the base-frame Jacobian's column i is ``(a_i x (p_ee - o_i), a_i)`` for a revolute
joint with world axis ``a_i`` through ``o_i``, ``(a_i, 0)`` for a prismatic one (pinocchio's
``LOCAL_WORLD_ALIGNED`` at the EE frame). ``tests/rrs/test_chain.py`` compares both with
pinocchio's. Arms pinocchio models differently (a tree, a joint with several degrees of
freedom) have no chain and keep pinocchio's kinematics in the IK loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit

REVOLUTE, PRISMATIC = 0, 1
#: pinocchio joint models -> (kind, axis in the joint frame); None: read the model's axis.
_JOINTS: dict[str, tuple[int, tuple[float, float, float] | None]] = {
    "JointModelRX": (REVOLUTE, (1.0, 0.0, 0.0)), "JointModelRY": (REVOLUTE, (0.0, 1.0, 0.0)),
    "JointModelRZ": (REVOLUTE, (0.0, 0.0, 1.0)), "JointModelRevoluteUnaligned": (REVOLUTE, None),
    "JointModelPX": (PRISMATIC, (1.0, 0.0, 0.0)), "JointModelPY": (PRISMATIC, (0.0, 1.0, 0.0)),
    "JointModelPZ": (PRISMATIC, (0.0, 0.0, 1.0)), "JointModelPrismaticUnaligned": (PRISMATIC, None),
}  # fmt: skip


@dataclass(frozen=True)
class Chain:
    """The arm as numbers.

    Attributes:
        kinds: Per joint, :data:`REVOLUTE` or :data:`PRISMATIC`, shape (n,).
        placements: Each joint's placement in its parent joint's frame, (n, 4, 4).
        axes: Each joint's unit axis in its own frame, (n, 3).
        ee: The EE frame's placement in the last joint's frame, (4, 4).
    """

    kinds: NDArray[np.int64]
    placements: NDArray[np.float64]
    axes: NDArray[np.float64]
    ee: NDArray[np.float64]

    @classmethod
    def from_model(cls, model: Any, ee_frame_id: int) -> Chain | None:
        """The chain of a pinocchio model, or None where it is not a serial chain of
        one-degree-of-freedom joints ending at the EE frame's joint."""
        n = model.njoints - 1
        if model.nq != n or model.nv != n or int(model.frames[ee_frame_id].parentJoint) != n:
            return None
        kinds, axes = [], []
        for i in range(1, n + 1):
            joint = model.joints[i]
            known = _JOINTS.get(joint.shortname())
            if known is None or int(model.parents[i]) != i - 1:
                return None
            axis = known[1] if known[1] is not None else tuple(np.asarray(joint.extract().axis))
            kinds.append(known[0])
            axes.append(np.asarray(axis, dtype=float) / np.linalg.norm(axis))
        placements = np.stack([model.jointPlacements[i].homogeneous for i in range(1, n + 1)])
        ee = np.asarray(model.frames[ee_frame_id].placement.homogeneous, dtype=float)
        return cls(np.asarray(kinds, dtype=np.int64), np.ascontiguousarray(placements),
                   np.ascontiguousarray(axes), np.ascontiguousarray(ee))  # fmt: skip


@jit
def fk_jacobian(kinds: Any, placements: Any, axes: Any, ee: Any,
                q: Any) -> tuple[Any, Any, Any]:  # fmt: skip
    """EE position (3,), rotation (3, 3) and base-frame Jacobian (6, n) at q (n,).

    Written as scalar loops over (R, p) pairs: the matrices are 3 x 3, too small for BLAS.
    """
    n = len(q)
    rot, pos = np.eye(3), np.zeros(3)
    origins, world_axes = np.empty((n, 3)), np.empty((n, 3))
    nxt, motion = np.empty((3, 3)), np.empty((3, 3))
    for i in range(n):
        _compose(rot, pos, placements[i, :3, :3], placements[i, :3, 3], nxt)
        a = axes[i]
        origins[i] = pos
        for r in range(3):
            world_axes[i, r] = rot[r, 0] * a[0] + rot[r, 1] * a[1] + rot[r, 2] * a[2]
        if kinds[i] == REVOLUTE:  # Rodrigues: cos I + sin [a]x + (1 - cos) a a^T
            c, s = math.cos(q[i]), math.sin(q[i])
            for r in range(3):
                for k in range(3):
                    motion[r, k] = (1.0 - c) * a[r] * a[k] + (c if r == k else 0.0)
            motion[0, 1] -= s * a[2]
            motion[0, 2] += s * a[1]
            motion[1, 0] += s * a[2]
            motion[1, 2] -= s * a[0]
            motion[2, 0] -= s * a[1]
            motion[2, 1] += s * a[0]
            _compose(rot, pos, motion, np.zeros(3), nxt)
        else:
            _compose(rot, pos, np.eye(3), q[i] * a, nxt)
    _compose(rot, pos, ee[:3, :3], ee[:3, 3], nxt)
    jac = np.zeros((6, n))
    for i in range(n):
        a = world_axes[i]
        if kinds[i] == REVOLUTE:
            d = pos - origins[i]
            jac[0, i] = a[1] * d[2] - a[2] * d[1]
            jac[1, i] = a[2] * d[0] - a[0] * d[2]
            jac[2, i] = a[0] * d[1] - a[1] * d[0]
            jac[3:, i] = a
        else:
            jac[:3, i] = a
    return pos, rot, jac


@jit
def _compose(rot: Any, pos: Any, r: Any, p: Any, scratch: Any) -> None:
    """(rot, pos) <- (rot, pos) (r, p) in place: pos += rot p, rot = rot r."""
    for i in range(3):
        pos[i] += rot[i, 0] * p[0] + rot[i, 1] * p[1] + rot[i, 2] * p[2]
    for i in range(3):
        for j in range(3):
            scratch[i, j] = rot[i, 0] * r[0, j] + rot[i, 1] * r[1, j] + rot[i, 2] * r[2, j]
    rot[:, :] = scratch


@jit
def log3(r: Any) -> Any:
    """Rotation vector (3,) of a rotation matrix (3, 3), rad, angle in [0, pi] (pinocchio's
    ``log3``): ``theta / (2 sin theta) vee(R - R^T)``, its series near 0, and the axis from
    the diagonal, ``R_kk = cos + (1 - cos) a_k^2``, near pi; theta from atan2 of the sine
    and cosine."""
    c = min(max((r[0, 0] + r[1, 1] + r[2, 2] - 1.0) / 2.0, -1.0), 1.0)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])  # 2 sin(theta) a
    theta = math.atan2(0.5 * math.sqrt(np.dot(w, w)), c)  # acos(c) loses digits near pi
    if theta < 1e-4:  # theta / (2 sin theta) = (1 + theta^2 / 6 + ...) / 2
        return 0.5 * (1.0 + theta * theta / 6.0) * w
    if theta < math.pi - 1e-3:
        return theta / (2.0 * math.sin(theta)) * w
    k = int(np.argmax(np.array([r[0, 0], r[1, 1], r[2, 2]])))
    a = np.empty(3)
    a[k] = math.sqrt(max((r[k, k] - c) / (1.0 - c), 0.0))
    for j in range(3):
        if j != k:
            a[j] = (r[k, j] + r[j, k]) / (2.0 * (1.0 - c) * a[k])
    a /= math.sqrt(np.dot(a, a))
    if np.dot(a, w) < 0.0:
        a = -a
    return theta * a
