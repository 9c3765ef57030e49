"""Scripted demonstrations succeed in physics and leave objects where the task says."""

from __future__ import annotations

import numpy as np
import pytest

from examples import scene
from examples.demonstrator import Demonstrator, DemoStatus
from examples.sim import TabletopSim
from examples.tasks import FAMILIES, Layout, make_task, sample_layout


@pytest.fixture(scope="module")
def demo() -> Demonstrator:
    sim = TabletopSim()
    yield Demonstrator(sim, render_size=None)
    sim.close()


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_scripted_demo_succeeds(demo: Demonstrator, family: str, seed: int) -> None:
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0, 0]))
    task, layout = make_task(family, rng), sample_layout(rng)
    ep = demo.run(task, layout)
    assert ep.status is DemoStatus.SUCCESS, ep.reason
    sim = demo.sim
    # Check the physics directly, independently of the demonstrator's own judgement.
    for st in task.subtasks:
        if st.action_type == "release" and st.target == "drawer":
            obj = sim.body_pos(st.obj)
            drawer = sim.body_pos("drawer")
            assert np.all(np.abs(obj[:2] - drawer[:2]) < scene.DRAWER_INNER_HALF)
            assert obj[2] < 0.08  # below the drawer's rim
        elif st.action_type == "release":
            obj, plate = sim.body_pos(st.obj), sim.body_pos(st.target)
            assert np.linalg.norm(obj[:2] - plate[:2]) < scene.PLATE_RADIUS
            assert obj[2] > 2 * scene.PLATE_HALF_HEIGHT  # resting on top, not on the table
        elif st.action_type == "close":
            assert sim.drawer_opening <= scene.DRAWER_CLOSED_TOL
    # The subtask table tiles the episode and orders its events.
    subs = ep.subtasks
    assert subs[0].start == 0 and subs[-1].end == len(ep.frames) - 1
    for a, b in zip(subs, subs[1:], strict=False):
        assert b.start == a.end + 1
    for s, spec in zip(subs, task.subtasks, strict=True):
        assert s.start <= s.interaction_frame <= s.end
        assert s.spec == spec
        assert s.held_object == (spec.obj if spec.action_type == "release" else "")
    # Gripper events sit exactly on the interaction frames of grasp and release.
    grip = ep.actions[:, 6]
    for s in subs:
        if s.spec.action_type in ("grasp", "release"):
            want = 1.0 if s.spec.action_type == "grasp" else -1.0
            assert grip[s.interaction_frame] == want and grip[s.interaction_frame - 1] == -want


def test_unreachable_object_is_a_failed_attempt_not_a_crash(demo: Demonstrator) -> None:
    rng = np.random.default_rng(0)
    task = make_task("place_one", rng)
    layout = sample_layout(rng)
    far = dict(layout.objects)
    far[task.subtasks[0].target] = (1.6, 0.0, 0.0)  # off the table, beyond the arm's reach
    ep = demo.run(task, Layout(objects=far, plates=layout.plates))
    assert ep.status is not DemoStatus.SUCCESS
    assert ep.frames == [] and ep.reason
