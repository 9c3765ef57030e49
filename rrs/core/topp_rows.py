"""TOPP-RA's problem (Pham & Pham 2018): second-order linear limits at the gridpoints.

The path is discretised at gridpoints ``s_0 < ... < s_N``; the state is ``x = sd^2`` and
the control ``u = sdd``, constant on each stage, so ``x_{i+1} = x_i + 2 d_i u_i`` with
``d_i = s_{i+1} - s_i``. The limits at gridpoint ``i`` are rows

    a_ir u + b_ir x + c_ir <= 0,        0 <= x <= x_max_i,

built here as toppra builds them: collocation for an EE speed norm and acceleration
polytope, toppra's default *interpolation* scheme for per-joint accelerations. The
solver is :mod:`rrs.core.topp_ra`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class StageRows:
    """The limits of every gridpoint.

    Attributes:
        a, b, c: Row coefficients, shape (N + 1, R): ``a u + b x + c <= 0``.
        x_max: Upper bound on x per gridpoint, shape (N + 1,) (inf: none).
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c: NDArray[np.float64]
    x_max: NDArray[np.float64]


def interpolated(rows: StageRows, deltas: NDArray[np.float64]) -> StageRows:
    """toppra's *interpolation* discretisation: stage i also holds gridpoint i + 1's rows
    at ``x_{i+1} = x + 2 d_i u`` (u coefficient ``a_{i+1} + 2 d_i b_{i+1}``); the last
    gridpoint repeats its own."""
    h = np.concatenate([2.0 * deltas, [0.0]])[:, None]
    nxt = np.vstack([rows.a[1:], rows.a[-1:]]), np.vstack([rows.b[1:], rows.b[-1:]])
    c_next = np.vstack([rows.c[1:], rows.c[-1:]])
    a = np.hstack([rows.a, nxt[0] + h * nxt[1]])
    a[-1, rows.a.shape[1]:] = rows.a[-1]
    return StageRows(a, np.hstack([rows.b, nxt[1]]), np.hstack([rows.c, c_next]), rows.x_max)


def speed_accel_norm_rows(d1: NDArray[np.float64], d2: NDArray[np.float64], vmax: float,
                          amax: float, normals: NDArray[np.float64]) -> StageRows:  # fmt: skip
    """A path speed norm ``|p'| sd <= vmax`` and an acceleration norm ``|p' u + p'' x| <= amax``
    imposed through the polytope ``n_k . acc <= amax`` of ``normals`` (K, dof), scaled by the
    caller to lie inside the ball; ``d1``, ``d2``: p' and p'' at the gridpoints (N + 1, dof)."""
    speed = np.linalg.norm(d1, axis=1)
    a, b = d1 @ normals.T, d2 @ normals.T
    return StageRows(a, b, np.full_like(a, -amax), (vmax / np.maximum(speed, 1e-12)) ** 2)


def joint_box_rows(d1: NDArray[np.float64], d2: NDArray[np.float64], vlim: NDArray[np.float64],
                   alim: NDArray[np.float64], grid: NDArray[np.float64]) -> StageRows:  # fmt: skip
    """Per-joint ``|q'_j sd| <= v_j`` at the gridpoints and ``|q'_j u + q''_j x| <= a_j`` by
    toppra's default for joint accelerations, the interpolation scheme."""
    with np.errstate(divide="ignore"):
        x_max = np.min((vlim / np.abs(d1)) ** 2, axis=1)
    a, b = np.hstack([d1, -d1]), np.hstack([d2, -d2])
    c = -np.broadcast_to(np.concatenate([alim, alim]), a.shape)
    return interpolated(StageRows(a, b, c, x_max), np.diff(grid))
