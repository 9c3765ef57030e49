"""Compile (or load) every numba kernel once: ``python -m rrs.core.kernels``.

The compiled parts (the IK, the junction scores, the relative rotations of EE-delta
actions and the ``numba`` TOPP-RA) compile on their first call in a fresh install (about
40 s on a 2-core machine) and load from numba's on-disk cache afterwards. Running this
module after an install (``make test`` does) moves that pause out of the first command
and keeps parallel processes from compiling the same kernels.
"""

from __future__ import annotations

import time

import numpy as np

from rrs.core._jit import HAVE_NUMBA
from rrs.core.hermite import HermiteCurve
from rrs.core.ik import solve_ik
from rrs.core.junction import select_junction
from rrs.core.orientation import relative_rotvec
from rrs.core.robot import RobotModel
from rrs.core.robots import PRESETS
from rrs.core.timing import (
    CartesianLimits,
    JointLimitsVA,
    TimingConfig,
    time_cartesian_curve,
    time_joint_path,
)


def compile_all() -> float:
    """Call each kernel with the argument types the toolkit uses; seconds taken."""
    t0 = time.perf_counter()
    for arm in ("so101", "panda"):  # the task-priority step (5 joints) and the full one (7)
        robot = RobotModel.from_spec(PRESETS[arm])
        q = (robot.limits.lower + robot.limits.upper) / 2
        pos, quat = robot.fk(q)
        solve_ik(robot, pos + 0.01, quat, q)
    numba = TimingConfig(solver="numba")
    waypoints = np.linspace(0.0, 0.5, 6)[:, None] * np.ones(5)
    limits = JointLimitsVA(np.ones(5), np.ones(5))
    for end_speed in (0.0, 50.0):  # feasible, then the reachable-set explanation
        time_joint_path(waypoints, limits=limits, fps=20.0, end_speed=end_speed, config=numba)
    curve = HermiteCurve(np.zeros(3), np.full(3, 0.1), np.array([0.0, 0.0, 1.0]))
    time_cartesian_curve(curve, limits=CartesianLimits(0.5, 2.0), fps=20.0, config=numba)
    select_junction(np.linspace(0.0, 0.3, 12)[:, None] * np.ones(3), np.zeros(3), d_max=0.5)
    relative_rotvec(np.tile([0.0, 0.0, 0.0, 1.0], (2, 1)), np.tile([0.0, 0.0, 0.1, 1.0], (2, 1)))
    return time.perf_counter() - t0


def main() -> None:
    if not HAVE_NUMBA:
        print("numba is not installed: the kernels run as Python (pip install numba)")
        return
    print(f"numba kernels ready in {compile_all():.1f} s (cached beside rrs/core)")


if __name__ == "__main__":
    main()
