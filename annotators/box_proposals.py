"""Seed boxes found for you: an open-vocabulary detector proposes each target's box.

``rrs propose-boxes DATASET --registry R --detector-path DIR --out boxes.yaml`` reads, per
episode and camera, the frame the boxes are for (frame 0 by default), asks the detector for
every object the episode's registry subtasks name (``red_cube`` is asked as "red cube"),
and writes the best box of each as the seed file ``rrs annotate --boxes`` reads. The user
checks the file (or the dashboard's label page) instead of writing it. An object whose best
score is under ``threshold`` is left out and listed in the summary, never guessed.

The built-in detector is OWLv2 (``transformers``' ``Owlv2ForObjectDetection``) from a local
directory (``save_pretrained`` of e.g. google/owlv2-base-patch16-ensemble): no download.
Any class with :meth:`BoxDetector.detect` is a plug-in (``--detector module:attr``).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require
from rrs.core.errors import ConfigError

__all__ = ["BoxDetector", "Detection", "Owlv2Detector", "load_detector", "phrase_of"]


@dataclass(frozen=True)
class Detection:
    """The best box of one phrase in one image.

    Attributes:
        phrase: The text query.
        box: ``(x0, y0, x1, y1)`` pixels of the image, exclusive upper corner.
        score: The detector's confidence in [0, 1].
    """

    phrase: str
    box: tuple[int, int, int, int]
    score: float


class BoxDetector(Protocol):
    """Finds, for each phrase, its best box in an image."""

    def detect(self, image: NDArray[np.uint8], phrases: Sequence[str]) -> list[Detection]:
        """One :class:`Detection` per phrase, in order, for an RGB image (H, W, 3) uint8."""
        ...


def phrase_of(name: str) -> str:
    """The text query of an object name: ``red_cube`` -> ``"red cube"``."""
    return name.replace("_", " ").strip()


def _pixels(cxcywh: NDArray[np.float64], side: int, height: int,
            width: int) -> tuple[int, int, int, int]:  # fmt: skip
    """A normalised (cx, cy, w, h) box of the padded ``side`` x ``side`` input as pixels of
    the ``height`` x ``width`` image (OWLv2 pads at the bottom and right), clipped, at
    least one pixel wide."""
    cx, cy, w, h = (float(v) * side for v in cxcywh)
    x0 = int(np.clip(np.floor(cx - w / 2), 0, width - 1))
    y0 = int(np.clip(np.floor(cy - h / 2), 0, height - 1))
    x1 = int(np.clip(np.ceil(cx + w / 2), x0 + 1, width))
    y1 = int(np.clip(np.ceil(cy + h / 2), y0 + 1, height))
    return x0, y0, x1, y1


class Owlv2Detector:
    """OWLv2 from a local ``save_pretrained`` directory (model and processor).

    For each phrase the box whose class logit for it is highest is taken, with the
    sigmoid of that logit as its score: one proposal per phrase, however the boxes rank.
    """

    def __init__(self, path: str | Path, *, device: str = "cpu") -> None:
        tf, self._torch = require("transformers"), require("torch")
        path = Path(path)
        if not (path / "config.json").is_file():
            raise ConfigError(f"--detector-path {path}: no OWLv2 checkpoint there (no "
                              "config.json); write one with save_pretrained")  # fmt: skip
        self.processor = tf.Owlv2Processor.from_pretrained(path)
        self.model = tf.Owlv2ForObjectDetection.from_pretrained(path).to(device).eval()
        self.device = device

    def detect(self, image: NDArray[np.uint8], phrases: Sequence[str]) -> list[Detection]:
        """See :meth:`BoxDetector.detect`."""
        if not phrases:
            return []
        h, w = image.shape[:2]
        inputs = self.processor(text=[list(phrases)], images=image, return_tensors="pt",
                                padding="max_length", truncation=True).to(self.device)  # fmt: skip
        with self._torch.no_grad():
            out = self.model(**inputs)
        logits = out.logits[0].float().cpu().numpy()  # (boxes, phrases)
        boxes = out.pred_boxes[0].float().cpu().numpy()  # (boxes, 4) cx cy w h
        best = logits.argmax(axis=0)
        return [Detection(p, _pixels(boxes[best[q]], max(h, w), h, w),
                          float(1.0 / (1.0 + np.exp(-logits[best[q], q]))))
                for q, p in enumerate(phrases)]  # fmt: skip


DETECTORS = ("owlv2",)


def load_detector(spec: str, *, path: str | Path | None = None, device: str = "cpu") -> Any:
    """``"owlv2"`` (needs ``path``) or ``"module:attr"`` (a detector class or factory called
    with no arguments)."""
    if spec == "owlv2":
        if path is None:
            raise ConfigError("--detector owlv2 needs --detector-path DIR (a local checkpoint)")
        return Owlv2Detector(path, device=device)
    module, _, attr = spec.partition(":")
    if not module or not attr:
        raise ConfigError(f"detector {spec!r}: use one of {list(DETECTORS)} or 'module:attr'")
    try:
        detector = getattr(importlib.import_module(module), attr)()
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"detector {spec!r} cannot be loaded: {exc}") from exc
    if not callable(getattr(detector, "detect", None)):
        raise ConfigError(f"detector {spec!r} has no detect(image, phrases) method")
    return detector
