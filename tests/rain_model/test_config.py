"""Configuration: paper presets, validation naming the field, JSON round trip, no torch."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from dataset_tools.rain_meta import ActionSpace
from rain_model import RainConfig, get_preset
from rain_model.configuration_rain import EncoderConfig, ModelConfig, TrainConfig
from rrs.core.errors import ConfigError


def test_presets_follow_the_paper_table():
    s, big = get_preset("rain-s"), get_preset("rain-l")
    widths = [
        (p.model.encoder.hidden_size, p.model.clip_dim, p.model.hidden_size) for p in (s, big)
    ]
    assert widths == [(384, 512, 768), (1024, 768, 1024)]
    for p in (s, big):
        assert (p.model.num_blocks, p.model.num_heads, p.model.encoder.patch_size) == (12, 12, 14)
        assert (p.model.chunk_size, p.model.plan_size) == (16, 8)
        t = p.train
        assert (t.lr, t.warmup_steps, t.grad_clip) == (1e-4, 2000, 1.0)
        weights = (t.lambda_fm, t.lambda_cons, t.lambda_dist, t.lambda_align, t.lambda_comp)
        assert weights == (1.0, 0.1, 0.3, 0.3, 1.2)
        d = p.deploy
        assert (d.flow_steps, d.execute_actions, d.switch_threshold, d.switch_consecutive) == (
            4,
            8,
            0.7,
            2,
        )
        assert p.model.encoder.pretrained


def test_unknown_preset_lists_the_valid_ones():
    with pytest.raises(ConfigError, match="rain-tiny"):
        get_preset("rain-xl")


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: EncoderConfig(image_size=100, patch_size=14), "encoder.image_size"),
        (lambda: EncoderConfig(hidden_size=100, num_heads=3), "encoder.hidden_size"),
        (lambda: ModelConfig(action_embedding="bert"), "model.action_embedding"),
        (lambda: ModelConfig(hidden_size=0), "model.hidden_size"),
        (lambda: TrainConfig(rrs_probability=1.5), "train.rrs_probability"),
        (lambda: TrainConfig(lr=-1.0), "train.lr"),
        (lambda: TrainConfig(image_shift=-2), "train.image_shift"),
        (lambda: get_preset("rain-tiny").replace(deploy={"switch_threshold": 2}), "deploy."),
        (lambda: get_preset("rain-tiny").replace(deploy={"execute_actions": 17}), "execute"),
    ],
)
def test_validation_names_the_bad_field(build, field):
    with pytest.raises(ConfigError, match=field):
        build()


def test_unresolved_model_names_the_empty_field():
    with pytest.raises(ConfigError, match="model.views"):
        get_preset("rain-s").model.check_resolved()


def test_dict_round_trip_and_unknown_keys():
    cfg = get_preset("rain-tiny").replace(model={"views": ("a", "b"), "action_types": ("grasp",)})
    assert RainConfig.from_dict(cfg.to_dict()) == cfg
    bad = cfg.to_dict()
    bad["train"]["learning_rate"] = 1.0
    with pytest.raises(ConfigError, match="train.learning_rate"):
        RainConfig.from_dict(bad)


def test_the_action_space_round_trips_and_older_configs_read_as_ee_deltas():
    """The checkpoint records how its actions are executed; a config.json written before the
    field existed is LIBERO's EE-delta convention."""
    joint = ActionSpace(kind="joint_absolute", pos_scale=1.0, rot_scale=1.0,
                        gripper_open=0.08, gripper_closed=0.0)  # fmt: skip
    cfg = get_preset("rain-tiny").replace(model={"action_space": joint})
    back = RainConfig.from_dict(json.loads(json.dumps(cfg.to_dict())))
    assert back.model.action_space == joint
    old = cfg.to_dict()
    del old["model"]["action_space"]
    assert RainConfig.from_dict(old).model.action_space.kind == "ee_delta"
    bad = cfg.to_dict()
    bad["model"]["action_space"]["scale"] = 1.0
    with pytest.raises(ConfigError, match="model.action_space.scale"):
        RainConfig.from_dict(bad)


def test_lazy_names_resolve_to_the_callables():
    import rain_model
    import rain_model.trainer  # noqa: F401  (a submodule import must not shadow `fit`)

    assert callable(rain_model.fit) and rain_model.fit.__name__ == "fit"
    assert rain_model.RainPolicy.__name__ == "RainPolicy"
    with pytest.raises(AttributeError):
        rain_model.does_not_exist  # noqa: B018


def test_configs_import_without_torch():
    code = "import sys, rain_model; rain_model.get_preset('rain-s'); print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
