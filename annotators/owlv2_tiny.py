"""A tiny, randomly initialised OWLv2 detector: the real classes, no download.

Tests use it to exercise :class:`annotators.box_proposals.Owlv2Detector` end to end (the
processor's padding and resizing, the text queries, the box post-processing) where the real
weights cannot be fetched; its boxes mean nothing. The tokenizer is CLIP's byte-level BPE
with a vocabulary of the 256 byte symbols (each alone and word-final) and no merges, so any
phrase tokenises, one token per character.
"""

from __future__ import annotations

import json
from pathlib import Path

from rrs.core._optional import require


def _byte_symbols() -> list[str]:
    """The 256 printable stand-ins of byte-level BPE (GPT-2's and CLIP's table)."""
    keep = list(range(ord("!"), ord("~") + 1)) + list(range(ord("¡"), ord("¬") + 1)) \
        + list(range(ord("®"), ord("ÿ") + 1))  # fmt: skip
    out, n = list(keep), 0
    for b in range(256):
        if b not in keep:
            keep.append(b)
            out.append(256 + n)
            n += 1
    return [chr(c) for c in out]


def save_tiny_owlv2(out: str | Path, *, image_size: int = 64, seed: int = 0) -> Path:
    """Write a random OWLv2 detector and its processor to ``out``; returns ``out``.

    Args:
        out: Directory (created).
        image_size: Model input size, px (a multiple of the 16 px patches).
        seed: Torch seed of the random weights.
    """
    torch, tf = require("torch"), require("transformers")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    symbols = _byte_symbols()
    vocab = {s: i for i, s in enumerate(symbols)}
    vocab.update({s + "</w>": 256 + i for i, s in enumerate(symbols)})
    vocab.update({"<|startoftext|>": 512, "<|endoftext|>": 513})
    (out / "vocab.json").write_text(json.dumps(vocab))
    (out / "merges.txt").write_text("#version: 0.2\n")
    tokenizer = tf.CLIPTokenizer(str(out / "vocab.json"), str(out / "merges.txt"),
                                 pad_token="!", model_max_length=16)  # fmt: skip
    config = tf.Owlv2Config(
        text_config={"vocab_size": len(vocab), "hidden_size": 32, "intermediate_size": 64,
                     "num_hidden_layers": 1, "num_attention_heads": 2,
                     "max_position_embeddings": 16, "bos_token_id": 512, "eos_token_id": 513,
                     "pad_token_id": 0},
        vision_config={"hidden_size": 32, "intermediate_size": 64, "num_hidden_layers": 1,
                       "num_attention_heads": 2, "image_size": image_size, "patch_size": 16},
        projection_dim=32,
    )  # fmt: skip
    torch.manual_seed(seed)
    model = tf.Owlv2ForObjectDetection(config).eval()
    processor = tf.Owlv2Processor(
        image_processor=tf.Owlv2ImageProcessor(size={"height": image_size, "width": image_size}),
        tokenizer=tokenizer,
    )
    model.save_pretrained(out)
    processor.save_pretrained(out)
    return out
