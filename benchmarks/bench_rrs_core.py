"""Throughput of the RRS core: retargeted-and-timed trajectories per second per core.

Run: ``python benchmarks/bench_rrs_core.py [--trials N]``. Single-threaded (BLAS threads
pinned to 1) and timed in process CPU time, so the figures are per core even on a shared
machine. A 2 s Panda reach (40 frames at 20 Hz, FK of
a smooth joint motion) is retargeted from seeded random start positions; each stage is
timed separately:

- junction: Eq. 7 selection;
- spline: the Hermite approach (Eq. 8-9: the N + 1 waypoints of Eq. 10 and the exact
  curve object TOPP-RA times) plus the orientation slerp at the timed samples;
- toppra: TOPP-RA timing, split into toppra's setup (constraints, solver wrapper),
  toppra's solve (controllable sets + forward pass) and ours (time law, dense limit
  check holding the output samples), measured on the same inputs;
- actions: EE-delta conversion (EE paths) or joint-absolute assembly;
- IK: damped least-squares IK along the approach (joint paths).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402

import numpy as np  # noqa: E402

from dataset_tools.rain_meta import ActionSpace  # noqa: E402
from rrs.core._topp import (  # noqa: E402
    TimeLaw,
    curve_path,
    make_accel_norm_constraint,
    make_speed_norm_constraint,
)
from rrs.core.actions import ee_delta_actions, joint_absolute_actions  # noqa: E402
from rrs.core.hermite import HermiteCurve, hermite_approach  # noqa: E402
from rrs.core.ik import solve_ik  # noqa: E402
from rrs.core.joint_approach import joint_approach  # noqa: E402
from rrs.core.junction import select_junction  # noqa: E402
from rrs.core.orientation import slerp  # noqa: E402
from rrs.core.retarget import reference_speed, retarget_ee  # noqa: E402
from rrs.core.retarget_joint import retarget_joint  # noqa: E402
from rrs.core.retarget_types import ApproachState, Reference, RetargetConfig  # noqa: E402
from rrs.core.robot import PANDA_HOME, RobotModel  # noqa: E402
from rrs.core.timing import (  # noqa: E402
    SOLVERS,
    CartesianLimits,
    JointLimitsVA,
    TimingConfig,
    time_cartesian_curve,
    time_joint_path,
)

FPS = 20.0
#: CPU time of this (single-threaded) process: figures per core that other jobs sharing the
#: machine do not inflate, unlike wall time.
_clock = time.process_time
SPACE = ActionSpace()
LIMITS = CartesianLimits(speed=0.5, acceleration=2.0)


def make_reference(robot: RobotModel) -> tuple[Reference, np.ndarray]:
    s = np.linspace(0.0, 1.0, 40)[:, None]
    q_a = np.array(PANDA_HOME) + [0.3, 0.1, 0.0, 0.2, 0.0, -0.1, 0.0]
    q_b = np.array(PANDA_HOME) + [-0.2, 0.35, 0.1, -0.1, 0.1, 0.25, 0.3]
    joints = q_a + (10 * s**3 - 15 * s**4 + 6 * s**5) * (q_b - q_a)
    poses = [robot.fk(q) for q in joints]
    pos, quats = np.array([p for p, _ in poses]), np.array([q for _, q in poses])
    acts = np.vstack([ee_delta_actions(pos, quats, -1.0, space=SPACE).actions, np.eye(7)[6]])
    return Reference(pos, quats, acts, FPS, 36, joints=joints), joints


def starts(ref: Reference, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return ref.positions[0] + rng.uniform(-0.1, 0.1, (n, 3))


def bench_ee(ref: Reference, x0s: np.ndarray, cfg: RetargetConfig) -> dict[str, float]:
    t: dict[str, float] = defaultdict(float)
    res_count: dict[int, int] = defaultdict(int)
    ok = 0
    for x0 in x0s:
        c0 = _clock()
        j = select_junction(ref.positions, x0, d_max=cfg.d_max, theta_max=cfg.theta_max,
                            interaction_index=ref.interaction_index)  # fmt: skip
        c1 = _clock()
        t["junction"] += c1 - c0
        if not j.ok:
            continue
        hermite_approach(x0, j.point, j.tangent, cfg.n_steps)  # Eq. 10's geometric path
        curve = HermiteCurve(x0, j.point, j.tangent)
        c2 = _clock()
        timed = time_cartesian_curve(curve, limits=LIMITS, fps=FPS, end_speed=reference_speed(
            ref.positions, j.index, FPS), config=cfg.timing)  # fmt: skip
        c3 = _clock()
        t["spline"] += c2 - c1
        t["toppra"] += c3 - c2
        if not timed.ok:
            continue
        res_count[timed.resolves] += 1
        quats = slerp(ref.quats[0], ref.quats[j.index], timed.path_s)
        c4 = _clock()
        ee_delta_actions(timed.positions, quats, -1.0, space=SPACE)
        c5 = _clock()
        t["spline"] += c4 - c3
        t["actions"] += c5 - c4
        ok += 1
    t["ok"] = ok
    print(f"  (shrink-and-resolve rounds: count of paths {dict(sorted(res_count.items()))})")
    return t


def bench_joint(robot: RobotModel, ref: Reference, x0s: np.ndarray,
                cfg: RetargetConfig) -> dict[str, float]:  # fmt: skip
    t: dict[str, float] = defaultdict(float)
    lim = JointLimitsVA(robot.limits.velocity, robot.limits.acceleration)
    assert ref.joints is not None
    res_count: dict[int, int] = defaultdict(int)
    ok = 0
    for x0 in x0s:
        c0 = _clock()
        j = select_junction(ref.positions, x0, d_max=cfg.d_max, theta_max=cfg.theta_max,
                            interaction_index=ref.interaction_index)  # fmt: skip
        c1 = _clock()
        t["junction"] += c1 - c0
        if not j.ok:
            continue
        pts = hermite_approach(x0, j.point, j.tangent, cfg.n_steps)
        qw = slerp(ref.quats[0], ref.quats[j.index], np.arange(len(pts)) / (len(pts) - 1.0))
        c2 = _clock()
        ja = joint_approach(robot, pts, qw, ref.joints[0], ref.joints[j.index], config=cfg.ik)
        c3 = _clock()
        timed = time_joint_path(ja.joints, limits=lim, fps=FPS, end_speed=reference_speed(
            ref.joints, j.index, FPS), config=cfg.timing)  # fmt: skip
        c4 = _clock()
        if timed.ok:
            joint_absolute_actions(timed.positions, -1.0)
            res_count[timed.resolves] += 1
            ok += 1
        c5 = _clock()
        t["spline"] += c2 - c1
        t["ik"] += c3 - c2
        t["toppra"] += c4 - c3
        t["actions"] += c5 - c4
    t["ok"] = ok
    print(f"  (shrink-and-resolve rounds: count of paths {dict(sorted(res_count.items()))})")
    return t


def toppra_split(ref: Reference, x0s: np.ndarray, cfg: RetargetConfig) -> dict[str, float]:
    """toppra setup / solve and our post-processing, on the same approaches."""
    import toppra.algorithm as algo

    t: dict[str, float] = defaultdict(float)
    n = 0
    for x0 in x0s:
        j = select_junction(ref.positions, x0, d_max=cfg.d_max, theta_max=cfg.theta_max,
                            interaction_index=ref.interaction_index)  # fmt: skip
        if not j.ok:
            continue
        v1 = reference_speed(ref.positions, j.index, FPS)
        c0 = _clock()
        path = curve_path(HermiteCurve(x0, j.point, j.tangent))
        grid = np.linspace(0.0, 1.0, cfg.timing.grid_points)
        d_end = float(np.linalg.norm(path(grid[-1:], 1)))
        cons = [make_speed_norm_constraint(LIMITS.speed),
                make_accel_norm_constraint(LIMITS.acceleration)]  # fmt: skip
        inst = algo.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")
        c1 = _clock()
        _, sd, _ = inst.compute_parameterization(0.0, v1 / d_end)
        c2 = _clock()
        if sd is None:
            continue
        law = TimeLaw.build(
            np.asarray(grid, dtype=np.float64), np.asarray(sd, dtype=np.float64), FPS
        )
        m = int(round(law.duration * FPS))
        law.evaluate(path, np.arange(8 * m + 1) / (8 * FPS))  # dense check holds the samples
        c3 = _clock()
        t["toppra setup"] += c1 - c0
        t["toppra solve"] += c2 - c1
        t["ours (law, check, sample)"] += c3 - c2
        n += 1
    t["n"] = n
    return t


def report(title: str, t: dict[str, float], n: int) -> None:
    stages = [k for k in t if k != "ok"]
    total = sum(t[k] for k in stages)
    print(f"\n{title}: {n} attempts, {int(t['ok'])} timed OK")
    print(f"  {n / total:8.0f} trajectories/s per core ({1e3 * total / n:.3f} ms each)")
    for k in stages:
        print(f"  {k:10s} {1e6 * t[k] / n:8.1f} us  {100 * t[k] / total:5.1f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--solver", default="toppra", choices=SOLVERS,
                    help="TOPP-RA implementation (TimingConfig.solver)")
    args = ap.parse_args()
    print(f"TOPP-RA solver: {args.solver}")
    robot = RobotModel.panda()
    ref, _ = make_reference(robot)
    x0s = starts(ref, args.trials)
    for grid in (40, 20):
        cfg = RetargetConfig(limits=LIMITS,
                             timing=TimingConfig(grid_points=grid, solver=args.solver))
        bench_ee(ref, x0s[:20], cfg)  # warm-up (imports, caches)
        report(f"EE paths, {grid} toppra gridpoints", bench_ee(ref, x0s, cfg), len(x0s))
        split = toppra_split(ref, x0s, cfg)
        n = int(split.pop("n"))
        tot = sum(split.values())
        print(f"  toppra split over {n} paths:")
        for k, v in split.items():
            print(f"    {k:28s} {1e6 * v / n:8.1f} us  {100 * v / tot:5.1f} %")
    import toppra.solverwrapper as sw

    c0 = _clock()
    for _ in range(200):
        sw.available_solvers(output_msg=False)
    probe = (_clock() - c0) / 200
    print(
        f"\n  of toppra's setup, {1e6 * probe:.0f} us per TOPPRA() is its solver probe "
        "(importlib find_spec of qpoases and cvxpy on every construction)"
    )
    cfg = RetargetConfig(limits=LIMITS, timing=TimingConfig(solver=args.solver))
    nj = max(20, args.trials // 4)
    bench_joint(robot, ref, x0s[:5], cfg)
    report("joint paths (IK + joint-space TOPP-RA)", bench_joint(robot, ref, x0s[:nj], cfg), nj)
    # end-to-end through the public function, and how often data-derived limits suffice
    c0 = _clock()
    res = [retarget_ee(ref, ApproachState(x, ref.quats[0], -1.0), space=SPACE, config=cfg)
           for x in x0s]  # fmt: skip
    dt = _clock() - c0
    print(
        f"\nretarget_ee end to end: {len(x0s) / dt:.0f} /s per core, "
        f"{sum(r.ok for r in res)}/{len(x0s)} OK with explicit limits {LIMITS}"
    )
    res = [retarget_ee(ref, ApproachState(x, ref.quats[0], -1.0), space=SPACE)
           for x in x0s]  # fmt: skip
    statuses: dict[str, int] = defaultdict(int)
    for r in res:
        statuses[r.status.value] += 1
    print(f"with limits from the reference's 99th percentile: {statuses.get('ok', 0)}/"
          f"{len(x0s)} OK; statuses: {dict(sorted(statuses.items()))}")  # fmt: skip
    # joint-absolute end to end: what rrs augment runs per candidate (command poses, IK seeded
    # at the current joints ending on a_{k*-1}, clamped joint TOPP-RA, runners-up junctions)
    lim = JointLimitsVA(robot.limits.velocity, robot.limits.acceleration)
    jcfg = RetargetConfig(joint_limits=lim, timing=TimingConfig(solver=args.solver))
    states = []
    for x in x0s[:nj]:
        ik = solve_ik(robot, x, ref.quats[0], ref.joints[0])  # type: ignore[index]
        states.append(ApproachState(x, ref.quats[0], -1.0, joints=ik.q))
    c0 = _clock()
    jacts = joint_absolute_actions(ref.joints, -1.0)  # type: ignore[arg-type]
    jref = Reference(ref.positions, ref.quats, np.vstack([jacts, np.append(jacts[-1, :-1], 1.0)]),
                     FPS, ref.interaction_index, joints=ref.joints)  # fmt: skip
    jres = [retarget_joint(jref, st, robot, config=jcfg) for st in states]
    dt = _clock() - c0
    jstat: dict[str, int] = defaultdict(int)
    for r in jres:
        jstat[r.status.value] += 1
    print(f"retarget_joint end to end: {len(states) / dt:.0f} /s per core "
          f"({1e3 * dt / len(states):.1f} ms each); "
          f"statuses: {dict(sorted(jstat.items()))}")  # fmt: skip


if __name__ == "__main__":
    main()
