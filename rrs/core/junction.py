"""Tangent-junction selection on a reference trajectory (RAIN Eq. 7).

For k in 1..M-2 with ``t_k = (r_{k+1} - r_{k-1}) / |.|``, ``v_k = (r_k - x0) / |.|`` and
``d_k = |r_k - x0|``::

    S_k = (v_k . t_k) (1 - d_k / d_max) (1 - k / M)

``k* = argmax S_k`` over the admissible indices: proximity ``d_k <= d_max``, directional
alignment ``v_k . t_k > cos(theta_max)``, and ``k`` before the reference's interaction
index. No admissible index is a status with a reason, never a silent fallback.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core._jit import jit
from rrs.core.errors import ConfigError

_EPS = 1e-9


class JunctionStatus(enum.Enum):
    """Outcome of junction selection."""

    OK = "ok"
    REFERENCE_TOO_SHORT = "reference_too_short"  # fewer than 3 points before the interaction
    NONE_WITHIN_DISTANCE = "none_within_distance"  # every d_k > d_max
    NONE_ALIGNED = "none_aligned"  # some within d_max, none of those aligned


@dataclass(frozen=True)
class JunctionResult:
    """The chosen junction, or why there is none.

    Attributes:
        status: Outcome.
        reason: Explanation with figures when not OK ("" when OK).
        index: k*, or -1 when not OK.
        score: S_{k*} (nan when not OK).
        point: r_{k*}, shape (3,), m (nan when not OK).
        tangent: t_{k*}, unit, shape (3,) (nan when not OK).
        scores: S_k for every k, shape (M,); nan at 0, M-1 and undefined k (d_k or the
            tangent chord zero); inadmissible k keep their value.
        admissible: Which k satisfy every constraint, shape (M,).
    """

    status: JunctionStatus
    reason: str
    index: int
    score: float
    point: NDArray[np.float64]
    tangent: NDArray[np.float64]
    scores: NDArray[np.float64]
    admissible: NDArray[np.bool_]

    @property
    def ok(self) -> bool:
        """Whether a junction was found."""
        return self.status is JunctionStatus.OK


def reference_tangents(reference: NDArray[np.float64]) -> NDArray[np.float64]:
    """Central-difference unit tangents t_k, shape (M, 3); nan rows at 0, M-1 and zero chords."""
    r = np.asarray(reference, dtype=float)
    t = np.full_like(r, np.nan)
    chord = r[2:] - r[:-2]
    norm = np.linalg.norm(chord, axis=1, keepdims=True)
    t[1:-1] = np.where(norm > _EPS, chord / np.maximum(norm, _EPS), np.nan)
    return t


@jit
def _scores(r: NDArray[np.float64], x: NDArray[np.float64], d_max: float, cos_max: float,
            last: int) -> tuple[Any, ...]:  # fmt: skip
    """Eq. 7 per reference point (a compiled kernel): tangents t (M, 3), distances d (M,),
    alignments v . t (M,), scores S (M,) and the near (d <= d_max, 1 <= k < last) and
    admissible (near and aligned) masks (M,); nan where undefined."""
    m = len(r)
    t, d = np.full((m, 3), np.nan), np.empty(m)
    align, scores = np.full(m, np.nan), np.full(m, np.nan)
    near, admissible = np.zeros(m, dtype=np.bool_), np.zeros(m, dtype=np.bool_)
    for k in range(m):
        if 0 < k < m - 1:
            chord = r[k + 1] - r[k - 1]
            norm = np.sqrt(chord[0] ** 2 + chord[1] ** 2 + chord[2] ** 2)
            if norm > _EPS:
                t[k] = chord / max(norm, _EPS)
        diff = r[k] - x
        d[k] = np.sqrt(diff[0] ** 2 + diff[1] ** 2 + diff[2] ** 2)
        if d[k] > _EPS:
            v = diff / max(d[k], _EPS)
            align[k] = v[0] * t[k, 0] + v[1] * t[k, 1] + v[2] * t[k, 2]
        if 0 < k < m - 1:
            scores[k] = align[k] * (1.0 - d[k] / d_max) * (1.0 - k / m)
        near[k] = 1 <= k < last and d[k] <= d_max
        admissible[k] = near[k] and (-2.0 if np.isnan(align[k]) else align[k]) > cos_max
    return t, d, align, scores, near, admissible


def _check(reference: NDArray[np.float64], x0: NDArray[np.float64], d_max: float,
           theta_max: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # fmt: skip
    r, x = np.ascontiguousarray(reference, dtype=float), np.ascontiguousarray(x0, dtype=float)
    if r.ndim != 2 or r.shape[1] != 3 or x.shape != (3,):
        raise ConfigError(f"reference (M, 3) and x0 (3,) expected, got {r.shape} and {x.shape}")
    if not (np.isfinite(r).all() and np.isfinite(x).all()):
        raise ConfigError("reference and x0 must be finite")
    if not d_max > 0 or not 0 < theta_max < np.pi:
        raise ConfigError(f"need d_max > 0 and 0 < theta_max < pi, got {d_max}, {theta_max}")
    return r, x


def select_junction(
    reference: NDArray[np.float64],
    x0: NDArray[np.float64],
    *,
    d_max: float,
    theta_max: float = np.pi / 3,
    interaction_index: int | None = None,
) -> JunctionResult:
    """Choose the tangent junction k* of Eq. 7.

    Args:
        reference: Reference EE positions r_0..r_{M-1}, shape (M, 3), m.
        x0: Approach start (current EE position), shape (3,), m.
        d_max: Proximity radius and score normalisation, m.
        theta_max: Largest angle between approach direction and tangent, rad.
        interaction_index: Index of the reference's interaction point; the junction must
            come strictly before it. Default M - 1 (no extra restriction).

    Returns:
        The :class:`JunctionResult`.
    """
    r, x = _check(reference, x0, d_max, theta_max)
    m = len(r)
    last = m - 1 if interaction_index is None else min(int(interaction_index), m - 1)
    t, d, align, scores, near, admissible = _scores(r, x, float(d_max), float(np.cos(theta_max)),
                                                    int(last))  # fmt: skip
    nan3 = np.full(3, np.nan)
    if last < 2:
        why = f"reference has {m} points, interaction at {last}: no k in 1..min(M-2, i_int-1)"
        return JunctionResult(JunctionStatus.REFERENCE_TOO_SHORT, why, -1, np.nan, nan3, nan3,
                              scores, np.zeros(m, dtype=bool))  # fmt: skip
    if not admissible.any():
        window = slice(1, last)
        if not near.any():
            why = f"no reference point before the interaction within d_max={d_max:.3g} m "
            why += f"(closest {np.min(d[window]):.3g} m)"
            status = JunctionStatus.NONE_WITHIN_DISTANCE
        else:
            best = float(np.max(np.nan_to_num(align[near], nan=-1.0)))
            why = f"no point within d_max aligned within theta_max={np.degrees(theta_max):.1f} deg "
            why += f"(best cos {best:.3f} <= {np.cos(theta_max):.3f})"
            status = JunctionStatus.NONE_ALIGNED
        return JunctionResult(status, why, -1, np.nan, nan3, nan3, scores, admissible)
    ks = int(np.argmax(np.where(admissible, scores, -np.inf)))
    return JunctionResult(JunctionStatus.OK, "", ks, float(scores[ks]), r[ks].copy(),
                          t[ks].copy(), scores, admissible)  # fmt: skip


def ranked_junctions(
    result: JunctionResult, reference: NDArray[np.float64], count: int, *, spacing: int = 1
) -> list[JunctionResult]:
    """The ``count`` best admissible junctions of a selection, best (k*) first.

    The runners-up are the next admissible k by S_k; a retarget tries them in order when
    the approach to a better one cannot be timed under the limits, so k* is the best
    admissible point whose approach is also feasible.

    Args:
        result: The selection of :func:`select_junction` on ``reference``.
        reference: The reference positions it was made on, shape (M, 3), m.
        count: How many to return at most (>= 1).
        spacing: A runner-up is at least this many frames from every better one taken
            (neighbouring points fail alike: 1 takes every admissible k).
    """
    if not result.ok:
        return [result]
    order = np.argsort(-np.where(result.admissible, result.scores, -np.inf), kind="stable")
    ks: list[int] = []
    for k in order:
        if len(ks) >= max(1, count) or not result.admissible[k]:
            break
        if all(abs(int(k) - j) >= spacing for j in ks):
            ks.append(int(k))
    r = np.asarray(reference, dtype=float)
    t = reference_tangents(r)
    return [
        dataclasses.replace(
            result, index=k, score=float(result.scores[k]), point=r[k].copy(), tangent=t[k].copy()
        )
        for k in ks
    ]
