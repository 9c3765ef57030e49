"""The mask-confidence figure: plausible frames counted from the masks alone."""

from __future__ import annotations

import numpy as np
import pytest

from annotators.mask_confidence import ConfidenceRule, MaskConfidence, mask_confidence
from rrs.core.errors import ConfigError


def _square(t: int, y: int, x: int, side: int = 4, size: int = 40) -> np.ndarray:
    m = np.zeros((t, size, size), bool)
    m[:, y : y + side, x : x + side] = True
    return m


def test_a_steady_mask_is_fully_trusted() -> None:
    c = mask_confidence(_square(10, 5, 5), 0)
    assert (c.frames, c.plausible, c.empty, c.jumps, c.area) == (10, 10, 0, 0, 0)
    assert c.confidence == 1.0


def test_lost_jumped_and_swollen_frames_are_counted_apart() -> None:
    m = _square(20, 5, 5)
    m[6:9] = False  # hidden for 3 frames
    m[12, :, :] = False
    m[12, 30:34, 30:34] = True  # a look-alike 35 px away (diagonal 56 px: reach 14 px)
    m[15, 2:20, 2:20] = True  # swells to 20x the seed's area
    c = mask_confidence(m, 0)
    assert (c.empty, c.jumps, c.area) == (3, 1, 1)
    assert c.plausible == 20 - 5 and c.confidence == pytest.approx(0.75)


def test_the_seed_frame_anchors_both_directions_and_counts_once() -> None:
    m = _square(9, 5, 5)
    m[:4] = _square(4, 30, 30)  # before the seed the mask sat elsewhere: jumps
    c = mask_confidence(m, 4)
    assert c.plausible == 5 and c.jumps == 4


def test_episodes_add_up_and_bad_input_is_refused() -> None:
    a, b = MaskConfidence(10, 9, 1, 0, 0), MaskConfidence(10, 1, 9, 0, 0)
    assert (a + b).confidence == pytest.approx(0.5) and (a + b).to_dict()["empty"] == 10
    with pytest.raises(ConfigError, match="seed frame"):
        mask_confidence(np.zeros((3, 4, 4), bool), 5)
    with pytest.raises(ConfigError, match="area_factor"):
        ConfidenceRule(area_factor=1.0)
