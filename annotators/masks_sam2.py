"""SAM 2 video tracking on transformers' SAM 2 video classes (``--mask-tracker sam2``).

Built on ``transformers.Sam2VideoModel`` and ``Sam2VideoProcessor`` rather than Meta's
``sam2`` package: transformers is already a dependency, loads a local checkpoint with
``from_pretrained`` (no Hydra configs, no CUDA extension to compile) and runs on CPU and
CUDA alike.

One inference session per prompt frame of an episode (usually one: every seed at frame 0):
the boxes of the objects first seen at that frame are added, the frame is segmented, then
the masks propagate forward to the end and backward to frame 0, with SAM 2's memory of the
frames already tracked. (A single session for prompts at several frames would track an
object before its own prompt with no object pointers, which transformers 4.57 cannot do.)
Masks are the logits thresholded at 0, at the video's size.

Getting the weights (once, on a machine with network)::

    from transformers import Sam2VideoModel, Sam2VideoProcessor
    for cls in (Sam2VideoModel, Sam2VideoProcessor):
        cls.from_pretrained("facebook/sam2.1-hiera-tiny").save_pretrained("sam2.1-hiera-tiny")

then ``rrs annotate SRC --out DST --boxes boxes.yaml --mask-tracker sam2 --sam2-path
sam2.1-hiera-tiny``. Nothing is downloaded at run time: the directory must hold the model
(``config.json``, ``model.safetensors``) and the processor files.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from annotators.mask_tracker import ObjectPrompt
from rrs.core._optional import require
from rrs.core.errors import ConfigError

DEVICES = ("auto", "cpu", "cuda")


def _device(name: str) -> str:
    torch = require("torch")
    if name not in DEVICES and not name.startswith("cuda:"):
        raise ConfigError(f"SAM 2 device {name!r}: use one of {list(DEVICES)} or cuda:N")
    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError(f"SAM 2 device {name!r}: torch sees no CUDA device")
    return name


@dataclass
class Sam2Tracker:
    """SAM 2 video tracker from a local Hugging Face checkpoint directory.

    Attributes:
        path: Directory written by ``save_pretrained`` (model and processor).
        device: ``auto`` (CUDA when available), ``cpu``, ``cuda`` or ``cuda:N``.
    """

    path: Path
    device: str = "auto"
    follows_moving_camera: ClassVar[bool] = True  # memory attention, not a colour template
    _model: Any = field(default=None, init=False, repr=False)
    _processor: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.path = Path(self.path)
        if not (self.path / "config.json").is_file():
            raise ConfigError(
                f"--sam2-path {self.path}: no config.json; save a checkpoint there with "
                "Sam2VideoModel/Sam2VideoProcessor.save_pretrained (see annotators.masks_sam2)"
            )
        self.device = _device(self.device)
        transformers = require("transformers")
        try:
            self._model = transformers.Sam2VideoModel.from_pretrained(self.path).to(self.device)
            self._processor = transformers.Sam2VideoProcessor.from_pretrained(self.path)
        except (OSError, ValueError, KeyError) as exc:
            raise ConfigError(
                f"--sam2-path {self.path}: not a SAM 2 video checkpoint: {exc}"
            ) from exc
        self._model.eval()

    def track(
        self, frames: NDArray[np.uint8], *, seed_frame: int, box: tuple[int, int, int, int]
    ) -> NDArray[np.bool_]:
        """Masks (T, H, W) of one object (see :meth:`MaskTracker.track`)."""
        return self.track_objects(frames, [ObjectPrompt(1, seed_frame, box)])[1]

    def track_objects(
        self, frames: NDArray[np.uint8], prompts: Sequence[ObjectPrompt]
    ) -> dict[int, NDArray[np.bool_]]:
        """Masks (T, H, W) per object id, all objects in one SAM 2 session."""
        return {k: v > 0 for k, v in self.logits(frames, prompts).items()}

    def logits(
        self, frames: NDArray[np.uint8], prompts: Sequence[ObjectPrompt]
    ) -> dict[int, NDArray[np.float32]]:
        """Mask logits (T, H, W) float32 per object id, at the frames' size.

        Args:
            frames: RGB frames (T, H, W, 3) uint8.
            prompts: One box per object id (ids unique); a box is (x0, y0, x1, y1) pixels.
        """
        torch = require("torch")
        ids = [p.object_id for p in prompts]
        if not ids or len(set(ids)) != len(ids):
            raise ConfigError(f"SAM 2 needs one prompt per object id, got ids {ids}")
        t, h, w = frames.shape[:3]
        out: dict[int, NDArray[np.float32]] = {i: np.zeros((t, h, w), np.float32) for i in ids}
        with torch.inference_mode():
            for f in sorted({p.frame for p in prompts}):
                self._session(frames, f, [p for p in prompts if p.frame == f], out)
        return out

    def _session(self, frames: NDArray[np.uint8], frame: int, prompts: list[ObjectPrompt],
                 out: dict[int, NDArray[np.float32]]) -> None:  # fmt: skip
        """Track the objects prompted at ``frame`` through the clip into ``out``."""
        h, w = frames.shape[1:3]
        proc, model = self._processor, self._model
        session = proc.init_video_session(video=list(frames), inference_device=self.device)
        proc.add_inputs_to_inference_session(
            inference_session=session,
            frame_idx=frame,
            obj_ids=[p.object_id for p in prompts],
            input_boxes=[[list(map(float, p.box)) for p in prompts]],
        )

        def store(result: Any) -> None:
            masks = proc.post_process_masks([result.pred_masks], original_sizes=[[h, w]],
                                            binarize=False)[0]  # fmt: skip
            for k, oid in enumerate(session.obj_ids):
                out[oid][result.frame_idx] = masks[k, 0].float().cpu().numpy()

        store(model(inference_session=session, frame_idx=frame))
        for result in model.propagate_in_video_iterator(session, start_frame_idx=frame):
            store(result)
        if frame > 0:
            for result in model.propagate_in_video_iterator(
                session, start_frame_idx=frame, reverse=True
            ):
                store(result)
