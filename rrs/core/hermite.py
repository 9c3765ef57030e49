"""The cubic Hermite approach from the current EE position to the junction (Eq. 8-9).

``C(u) = h00 x0 + h10 D0 + h01 r + h11 D1`` with ``D0 = r - x0``, ``D1 = L t``,
``L = |r - x0|`` and ``h00 = 2u^3 - 3u^2 + 1``, ``h10 = u^3 - 2u^2 + u``,
``h01 = -2u^3 + 3u^2``, ``h11 = u^3 - u^2``; sampled at ``u_i = i / N_app``.
So ``C(0) = x0``, ``C(1) = r``, ``C'(0) = D0`` and ``C'(1) = L t``: the approach enters the
reference along its tangent. :func:`linear_approach` is the ablation's straight line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import ConfigError


def _check(x0: NDArray[np.float64], point: NDArray[np.float64], n_steps: int) -> None:
    if np.shape(x0) != (3,) or np.shape(point) != (3,):
        raise ConfigError(f"x0 and junction_point must have shape (3,): {np.shape(x0)}, "
                          f"{np.shape(point)}")  # fmt: skip
    if int(n_steps) < 1:
        raise ConfigError(f"n_steps must be >= 1, got {n_steps}")


# Basis coefficients: row j holds the cubic coefficients (u^3, u^2, u, 1) of
# (h00, h10, h01, h11)[j], so basis(u) = [u^3, u^2, u, 1] @ _COEF.T.
_COEF = np.array(
    [[2.0, -3.0, 0.0, 1.0], [1.0, -2.0, 1.0, 0.0], [-2.0, 3.0, 0.0, 0.0], [1.0, -1.0, 0.0, 0.0]]
)


def _powers(u: NDArray[np.float64], order: int) -> NDArray[np.float64]:
    """d^order/du^order of (u^3, u^2, u, 1), shape (n, 4)."""
    u = np.asarray(u, dtype=float)
    one, zero = np.ones_like(u), np.zeros_like(u)
    if order == 0:
        cols = (u**3, u**2, u, one)
    elif order == 1:
        cols = (3 * u**2, 2 * u, one, zero)
    elif order == 2:
        cols = (6 * u, 2 * one, zero, zero)
    else:
        raise ConfigError(f"order must be 0, 1 or 2, got {order}")
    return np.stack(cols, axis=1)


def hermite_basis(u: NDArray[np.float64], order: int = 0) -> NDArray[np.float64]:
    """Basis (h00, h10, h01, h11) or its ``order``-th derivative at u, shape (len(u), 4)."""
    return np.asarray(_powers(u, order) @ _COEF.T)


def hermite_curve(
    u: NDArray[np.float64],
    x0: NDArray[np.float64],
    junction_point: NDArray[np.float64],
    tangent: NDArray[np.float64],
    *,
    order: int = 0,
) -> NDArray[np.float64]:
    """Evaluate C(u) (or its derivative d^order C / du^order), shape (len(u), 3).

    Args:
        u: Curve parameters in [0, 1], shape (n,).
        x0: Start, shape (3,), m.
        junction_point: r_{k*}, shape (3,), m.
        tangent: Unit tangent t_{k*} of the reference at the junction, shape (3,).
        order: Derivative order (0, 1 or 2).
    """
    return np.asarray(_powers(u, order) @ _control(x0, junction_point, tangent))


def _control(
    x0: NDArray[np.float64], junction_point: NDArray[np.float64], tangent: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Polynomial coefficients (4, 3) of C(u): rows for u^3, u^2, u, 1."""
    x0, r = np.asarray(x0, dtype=float), np.asarray(junction_point, dtype=float)
    length = float(np.linalg.norm(r - x0))
    ctrl = np.stack([x0, r - x0, r, length * np.asarray(tangent, dtype=float)])
    return np.asarray(_COEF.T @ ctrl)


def hermite_approach(
    x0: NDArray[np.float64],
    junction_point: NDArray[np.float64],
    tangent: NDArray[np.float64],
    n_steps: int,
) -> NDArray[np.float64]:
    """The approach C(u_i), u_i = i / n_steps, i = 0..n_steps (Eq. 8-9).

    Returns:
        Positions, shape (n_steps + 1, 3), m; first ``x0``, last ``junction_point``.
    """
    _check(np.asarray(x0), np.asarray(junction_point), n_steps)
    u = np.arange(int(n_steps) + 1) / int(n_steps)
    pts = hermite_curve(u, x0, junction_point, tangent)
    pts[0], pts[-1] = x0, junction_point
    return pts


def linear_approach(
    x0: NDArray[np.float64], junction_point: NDArray[np.float64], n_steps: int
) -> NDArray[np.float64]:
    """The straight line x0 -> junction, n_steps + 1 evenly spaced points, shape (n+1, 3)."""
    _check(np.asarray(x0), np.asarray(junction_point), n_steps)
    u = (np.arange(int(n_steps) + 1) / int(n_steps))[:, None]
    return np.asarray((1 - u) * np.asarray(x0, float) + u * np.asarray(junction_point, float))


@dataclass(frozen=True)
class HermiteCurve:
    """The Eq. 8 curve as a callable ``curve(u, order) -> (n, 3)`` on u in [0, 1].

    Attributes:
        x0: Start, shape (3,), m.
        junction_point: End r_{k*}, shape (3,), m.
        tangent: Unit tangent t_{k*} at the end, shape (3,).
    """

    x0: NDArray[np.float64]
    junction_point: NDArray[np.float64]
    tangent: NDArray[np.float64]
    interval: float = 1.0

    def __post_init__(self) -> None:
        a, b, c, d = _control(self.x0, self.junction_point, self.tangent)  # u^3, u^2, u, 1
        # Horner rows per derivative order (TOPP-RA evaluates the curve thousands of times).
        object.__setattr__(self, "_rows", ((a, b, c, d), (3 * a, 2 * b, c), (6 * a, 2 * b)))

    def piecewise(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """One cubic piece on [0, 1]: breaks (2,) and coefficients (4, 1, 3), u^3 first."""
        return np.array([0.0, 1.0]), np.stack(self._rows[0])[:, None, :]  # type: ignore[attr-defined]

    def __call__(self, u: NDArray[np.float64], order: int) -> NDArray[np.float64]:
        if order not in (0, 1, 2):
            raise ConfigError(f"order must be 0, 1 or 2, got {order}")
        rows = self._rows[order]  # type: ignore[attr-defined]
        uu = np.asarray(u, dtype=float)[:, None]
        out = np.broadcast_to(rows[0], (len(uu), 3))
        for row in rows[1:]:
            out = out * uu + row
        return np.array(out, dtype=float)


@dataclass(frozen=True)
class LineCurve:
    """The straight line ``x0 + u (r - x0)`` as a callable ``curve(u, order)`` on [0, 1]."""

    x0: NDArray[np.float64]
    junction_point: NDArray[np.float64]
    interval: float = 1.0

    def piecewise(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """One piece on [0, 1]: breaks (2,) and coefficients (4, 1, 3), u^3 first."""
        x0 = np.asarray(self.x0, float)
        d = np.asarray(self.junction_point, float) - x0
        return np.array([0.0, 1.0]), np.stack([0.0 * d, 0.0 * d, d, x0])[:, None, :]

    def __call__(self, u: NDArray[np.float64], order: int) -> NDArray[np.float64]:
        u = np.asarray(u, dtype=float)[:, None]
        d = np.asarray(self.junction_point, float) - np.asarray(self.x0, float)
        if order == 0:
            return np.asarray(self.x0 + u * d)
        return np.asarray(np.broadcast_to(d if order == 1 else 0.0 * d, (len(u), 3)).copy())
