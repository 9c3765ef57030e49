"""Frozen encoders load from local directories only: DINOv2 and CLIP text (tiny, random)."""

from __future__ import annotations

import json
import string
from dataclasses import replace

import pytest
import torch
from transformers import CLIPTextConfig, CLIPTextModel, Dinov2Model

from rain_model import get_preset
from rain_model.checkpoint import load_pretrained, save_pretrained
from rain_model.encoders import clip_word_features, dinov2_config, load_dinov2
from rain_model.modeling_rain import RainModel
from rain_model.normalize import NormStats
from rrs.core.errors import ConfigError

TINY = get_preset("rain-tiny")
WORDS = ("grasp", "release", "open", "close")


def _model_config(**kw):
    return replace(
        TINY.model, views=("agentview",), action_types=WORDS, state_dim=8, action_dim=7, **kw
    )


@pytest.fixture(scope="module")
def dinov2_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("dinov2")
    torch.manual_seed(1)
    Dinov2Model(dinov2_config(TINY.model.encoder)).save_pretrained(d)
    return d


@pytest.fixture(scope="module")
def clip_dir(tmp_path_factory):
    """A character-level CLIP tokenizer (no merges) and a 32-wide random CLIP text model."""
    d = tmp_path_factory.mktemp("clip")
    tokens = ["<|startoftext|>", "<|endoftext|>"]
    tokens += [c for c in string.ascii_lowercase] + [c + "</w>" for c in string.ascii_lowercase]
    vocab = {t: i for i, t in enumerate(tokens)}
    (d / "vocab.json").write_text(json.dumps(vocab))
    (d / "merges.txt").write_text("#version: 0.2\n")
    from transformers import CLIPTokenizer

    CLIPTokenizer(str(d / "vocab.json"), str(d / "merges.txt")).save_pretrained(d)
    cfg = CLIPTextConfig(
        vocab_size=len(vocab),
        hidden_size=32,
        intermediate_size=64,
        num_hidden_layers=1,
        num_attention_heads=2,
        max_position_embeddings=16,
        bos_token_id=0,
        eos_token_id=1,
        pad_token_id=1,
    )
    torch.manual_seed(2)
    CLIPTextModel(cfg).save_pretrained(d)
    return d


def test_dinov2_loads_from_a_local_directory(dinov2_dir):
    enc_cfg = replace(TINY.model.encoder, path=str(dinov2_dir), pretrained=True)
    ref = Dinov2Model.from_pretrained(dinov2_dir)
    model = RainModel.build(_model_config(encoder=enc_cfg), NormStats.identity(8, 7))
    for k, v in ref.state_dict().items():
        torch.testing.assert_close(model.encoder.model.state_dict()[k], v, rtol=0, atol=0)
    assert not any(p.requires_grad for p in model.encoder.parameters())


def test_missing_or_wrong_encoder_paths_say_what_to_pass(dinov2_dir, tmp_path):
    with pytest.raises(ConfigError, match=r"encoder\.path is not set.*pretrained=False"):
        load_dinov2(get_preset("rain-s").model.encoder)
    with pytest.raises(ConfigError, match="not a local model directory"):
        load_dinov2(replace(get_preset("rain-s").model.encoder, path=str(tmp_path)))
    with pytest.raises(ConfigError, match="encoder.hidden_size=384"):
        load_dinov2(replace(get_preset("rain-s").model.encoder, path=str(dinov2_dir)))
    with pytest.raises(ConfigError, match="model.clip_path"):
        clip_word_features(WORDS, None, expected_dim=32)


def test_clip_action_embedding_is_frozen_and_survives_a_checkpoint(clip_dir, tmp_path):
    feats = clip_word_features(WORDS, str(clip_dir), expected_dim=32)
    assert feats.shape == (4, 32)
    assert torch.cdist(feats, feats)[~torch.eye(4, dtype=torch.bool)].min() > 1e-3
    with pytest.raises(ConfigError, match="model.clip_dim=64"):
        clip_word_features(WORDS, str(clip_dir), expected_dim=64)
    cfg = TINY.replace(model=_model_config(action_embedding="clip", clip_path=str(clip_dir)))
    model = RainModel.build(cfg.model, NormStats.identity(8, 7))
    torch.testing.assert_close(model.type_embedding.text_features, feats)
    assert "type_embedding.text_features" not in dict(model.named_parameters())
    save_pretrained(model, cfg, tmp_path / "m")
    loaded, _ = load_pretrained(tmp_path / "m")
    torch.testing.assert_close(loaded.type_embedding.text_features, feats, rtol=0, atol=0)
    e = loaded.type_embedding(torch.tensor([0, 1]))
    torch.testing.assert_close(e, model.type_embedding(torch.tensor([0, 1])))
