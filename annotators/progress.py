"""Progress labels (Eq. 5): completion y_t, S_dist and S_align.

With (p_g, R_g) the demonstrated interaction pose (the EE pose at the subtask's interaction
frame) and (p_ee, R_ee) the EE pose at frame t:

- ``S_dist = exp(-alpha |p_ee - p_g|)``, alpha in 1/m (default 10, recorded in meta/rain);
- ``S_align = 0.5 (1 + (tr(R_ee^T R_g) - 1) / 2)``: 1 when aligned, 0 when rotated by pi;
- ``y_t = 1`` for frames no more than ``window`` seconds before the subtask's end, else 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from rrs.core.errors import ConfigError

#: Default alpha of S_dist, 1/m: S_dist = 0.37 at 10 cm, 0.9 at 1 cm.
DEFAULT_ALPHA = 10.0
#: Default completion window, s. It spans the scripted demonstrator's pause after each
#: interaction (0.6 s after a grasp, 0.5 s after a release; the gripper settles within
#: 2 frames) so that y_t flips where the state changes (the gripper width), never inside a
#: motionless pause a Progress Head cannot tell apart; 0.25 s flipped 3 frames into the
#: grasp pause and the head could not exceed ~0.5. With completion judged every control step
#: (deploy.progress_every = 1) two consecutive steps need only 0.1 s at 20 Hz.
DEFAULT_COMPLETION_WINDOW = 0.45


@dataclass(frozen=True)
class ProgressParams:
    """Parameters of the progress labels.

    Attributes:
        alpha: S_dist decay rate, 1/m.
        completion_window: Seconds before the subtask end from which y_t = 1.
    """

    alpha: float = DEFAULT_ALPHA
    completion_window: float = DEFAULT_COMPLETION_WINDOW

    def __post_init__(self) -> None:
        if self.alpha <= 0 or self.completion_window < 0:
            raise ConfigError(f"invalid progress params {self}: alpha > 0, window >= 0 (s)")


def s_dist(
    p_ee: NDArray[np.float64], p_g: NDArray[np.float64], alpha: float
) -> NDArray[np.float64]:
    """S_dist (T,) for EE positions (T, 3) and goal positions (T, 3) or (3,), m."""
    return np.exp(-alpha * np.linalg.norm(np.asarray(p_ee) - np.asarray(p_g), axis=-1))


def s_align(q_ee: NDArray[np.float64], q_g: NDArray[np.float64]) -> NDArray[np.float64]:
    """S_align (T,) for EE quaternions (T, 4) and goal quaternions (T, 4) or (4,), xyzw."""
    r_ee = Rotation.from_quat(np.atleast_2d(q_ee)).as_matrix()
    r_g = Rotation.from_quat(np.atleast_2d(q_g)).as_matrix()
    trace = np.einsum("tij,tij->t", r_ee, np.broadcast_to(r_g, r_ee.shape))  # tr(R_ee^T R_g)
    return 0.5 * (1.0 + (trace - 1.0) / 2.0)


def completion(
    frames: NDArray[np.int64], end: int, fps: float, window: float
) -> NDArray[np.float32]:
    """y_t (T,) for episode-local ``frames`` of a subtask that ends at frame ``end``."""
    remaining = (end - np.asarray(frames, dtype=np.float64)) / fps
    return (remaining <= window + 1e-9).astype(np.float32)
