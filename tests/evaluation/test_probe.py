"""The retarget probe: samples condition on another valid target; the figures are distances."""

from __future__ import annotations

import numpy as np
import pytest

from examples import scene
from examples.evaluation.probe import ProbeSample, collect_probe_samples, probe
from examples.evaluation.splits import Split, load_split
from rain_model.policy import PolicyOutput


class FixedEnd:
    """A policy whose plan always ends at ``end``, with a fixed completion."""

    def __init__(self, end):
        self.end = np.asarray(end, float)

    def predict(self, observation, action_type, masks=None, seed=None):
        plan = np.tile(self.end, (8, 1))
        return PolicyOutput(np.zeros((16, 7)), plan, 0.25, 0.0, 0.0)


def _sample(new, orig, action_type: str = "grasp") -> ProbeSample:
    return ProbeSample("e", action_type, "red_cube", {}, {}, np.array(new, float),
                       np.array(orig, float))  # fmt: skip


def test_probe_figures_are_distances_to_the_new_and_the_original_point() -> None:
    samples = [_sample([0.1, 0, 0], [0.4, 0, 0]), _sample([0.0, 0.3, 0], [0.0, 0.0, 0.0])]
    r = probe(FixedEnd([0.0, 0.0, 0.0]), "x", samples)
    assert r.samples == 2
    assert r.new_error_m == pytest.approx((0.1 + 0.3) / 2)
    assert r.orig_error_m == pytest.approx((0.4 + 0.0) / 2)
    assert r.closer_fraction == pytest.approx(0.5) and r.completion == pytest.approx(0.25)


def test_probe_figures_per_action_type() -> None:
    samples = [_sample([0.1, 0, 0], [0.4, 0, 0]), _sample([0.0, 0.3, 0], [0.0, 0.0, 0.0]),
               _sample([0.0, 0.0, 0.2], [0.0, 0.0, 0.5], "release")]
    by = probe(FixedEnd([0.0, 0.0, 0.0]), "x", samples).by_action
    assert by == {"grasp": {"samples": 2, "new_error_m": pytest.approx(0.2),
                            "closer_fraction": pytest.approx(0.5)},
                  "release": {"samples": 1, "new_error_m": pytest.approx(0.2),
                              "closer_fraction": pytest.approx(1.0)}}  # fmt: skip


@pytest.mark.slow
def test_probe_samples_retarget_to_other_valid_targets(sim) -> None:
    split = load_split("id")
    one = Split("id", "", split.episodes[:1])
    samples = collect_probe_samples(one, sim=sim, render_size=64, stride=16)
    assert samples
    ep = one.episodes[0]
    for s in samples:
        assert s.action_type in ("grasp", "release")
        if s.action_type == "grasp":
            assert s.target in ep.layout.objects  # another object of the layout
            np.testing.assert_allclose(s.new_point[:2], ep.layout.objects[s.target][:2], atol=0.02)
        else:
            assert s.target in scene.PLATES
        assert any(m.any() for m in s.masks.values())
        assert np.linalg.norm(s.new_point - s.orig_point) > 0.03
