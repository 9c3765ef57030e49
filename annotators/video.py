"""Writing label-inspection videos (H.264 MP4 through PyAV, no system FFmpeg needed)."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from rrs.core._optional import require
from rrs.core.errors import ConfigError


def write_mp4(path: str | Path, frames: list[NDArray[np.uint8]], *, fps: float) -> Path:
    """Encode RGB frames (H, W, 3) uint8 of equal size as an MP4 (padded to even sizes)."""
    av = require("av")
    if not frames:
        raise ConfigError("write_mp4 needs at least one frame")
    h, w = frames[0].shape[:2]
    hh, ww = h + h % 2, w + w % 2
    codec = "libx264" if "libx264" in av.codecs_available else "mpeg4"
    out = Path(path)
    with av.open(str(out), mode="w") as container:
        stream = container.add_stream(codec, rate=Fraction(fps).limit_denominator(1001))
        stream.width, stream.height, stream.pix_fmt = ww, hh, "yuv420p"
        for img in frames:
            if img.shape[:2] != (h, w):
                raise ConfigError(f"frame of size {img.shape[:2]} in a video of {(h, w)}")
            padded = np.zeros((hh, ww, 3), np.uint8)
            padded[:h, :w] = img
            for packet in stream.encode(av.VideoFrame.from_ndarray(padded, format="rgb24")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return out
