"""rrs inspect-rrs draws accepted label sets, one action type after another."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from rrs.cli import main


def test_draws_one_image_per_label_set(augmented: Path, tmp_path: Path) -> None:
    assert (
        main(
            ["inspect-rrs", str(augmented), "--out", str(tmp_path), "--count", "3", "--scale", "2"]
        )
        == 0
    )
    pngs = sorted(tmp_path.glob("rrs_ep*_frame*_slot*.png"))
    assert len(pngs) == 3
    for png in pngs:
        img = np.asarray(Image.open(png))
        assert img.shape[1] == 2 * 64 * 2  # two cameras side by side, 64 px upscaled twice
        magenta = (img[..., 0] > 200) & (img[..., 1] < 90) & (img[..., 2] > 200)
        assert magenta.any()  # the retarget target's mask is tinted
