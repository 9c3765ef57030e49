"""SAM 2 tracking wiring on a tiny randomly initialised model of transformers' SAM 2 classes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from annotators.masks import ObjectPrompt, load_tracker, track_all
from annotators.masks_sam2 import Sam2Tracker
from annotators.sam2_tiny import save_tiny_checkpoint
from rrs.core.errors import ConfigError

T, H, W = 6, 48, 64


@pytest.fixture(scope="module", autouse=True)
def one_thread() -> object:
    """One torch thread: on a loaded CI machine, more spin and run ten times slower."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return save_tiny_checkpoint(tmp_path_factory.mktemp("sam2") / "tiny")


@pytest.fixture(scope="module")
def tracker(tiny: Path) -> Sam2Tracker:
    return Sam2Tracker(tiny, device="cpu")


@pytest.fixture(scope="module")
def frames() -> np.ndarray:
    """A square moving right by 2 px a frame on a noisy background (T, H, W, 3)."""
    rng = np.random.default_rng(0)
    out = rng.integers(0, 60, (T, H, W, 3), dtype=np.uint8)
    for t in range(T):
        out[t, 10:22, 8 + 2 * t : 20 + 2 * t] = (200, 40, 40)
        out[t, 30:40, 40:52] = (40, 200, 40)
    return out


PROMPTS = [ObjectPrompt(3, 0, (8, 10, 20, 22)), ObjectPrompt(5, 2, (40, 30, 52, 40))]


def test_one_mask_per_object_id_at_the_video_size(tracker: Sam2Tracker, frames: np.ndarray) -> None:
    logits = tracker.logits(frames, PROMPTS)
    assert sorted(logits) == [3, 5]
    for v in logits.values():
        assert v.shape == (T, H, W) and v.dtype == np.float32 and np.isfinite(v).all()
        # every frame was segmented, both directions from the prompt (not SAM 2's -1024 "no
        # object" and not the zeros a skipped frame keeps)
        assert ((v != 0) & (v > -1000)).any(axis=(1, 2)).all()
    masks = track_all(tracker, frames, PROMPTS)  # the mask stage's entry point
    assert all(m.dtype == bool and m.shape == (T, H, W) for m in masks.values())
    assert all(np.array_equal(masks[i], logits[i] > 0) for i in (3, 5))


def test_prompts_act_at_their_own_frame_and_object(
    tracker: Sam2Tracker, frames: np.ndarray
) -> None:
    base = tracker.logits(frames, PROMPTS)
    moved = [PROMPTS[0], ObjectPrompt(5, 2, (30, 5, 60, 45))]
    other = tracker.logits(frames, moved)
    np.testing.assert_array_equal(other[3], base[3])  # objects are tracked independently
    assert not np.allclose(other[5][2], base[5][2])  # the box acts on its prompt frame
    later = tracker.logits(frames, [PROMPTS[0], ObjectPrompt(5, 4, (40, 30, 52, 40))])
    assert not np.allclose(later[5][4], base[5][4])  # prompt frame 4 instead of 2


def test_memory_carries_earlier_frames(tracker: Sam2Tracker, frames: np.ndarray) -> None:
    base = tracker.logits(frames, PROMPTS[:1])[3]
    changed = frames.copy()
    changed[1] = 255 - changed[1]  # only frame 1 differs
    got = tracker.logits(changed, PROMPTS[:1])[3]
    np.testing.assert_array_equal(got[0], base[0])  # the prompt frame sees no memory
    assert not np.allclose(got[3], base[3])  # frame 3 remembers frame 1


def test_same_input_gives_identical_masks(tiny: Path, frames: np.ndarray) -> None:
    a = Sam2Tracker(tiny, device="cpu").logits(frames, PROMPTS)
    b = Sam2Tracker(tiny, device="cpu").logits(frames, PROMPTS)
    assert all(np.array_equal(a[i], b[i]) for i in a)


def test_bad_checkpoint_and_missing_path_are_config_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no config.json"):
        Sam2Tracker(tmp_path)
    with pytest.raises(ConfigError, match="--sam2-path"):
        load_tracker("sam2")
    (tmp_path / "config.json").write_text("{}")
    with pytest.raises(ConfigError, match="not a SAM 2 video checkpoint"):
        Sam2Tracker(tmp_path, device="cpu")


def test_prompts_need_unique_ids(tracker: Sam2Tracker, frames: np.ndarray) -> None:
    with pytest.raises(ConfigError, match="one prompt per object id"):
        tracker.logits(frames, [PROMPTS[0], PROMPTS[0]])


@pytest.mark.skipif(not __import__("torch").cuda.is_available(), reason="needs a CUDA device")
def test_cuda_matches_cpu(tiny: Path, frames: np.ndarray) -> None:
    cpu = Sam2Tracker(tiny, device="cpu").logits(frames, PROMPTS)
    gpu = Sam2Tracker(tiny, device="cuda").logits(frames, PROMPTS)
    for i in cpu:
        assert np.mean((cpu[i] > 0) == (gpu[i] > 0)) > 0.99
        np.testing.assert_allclose(gpu[i], cpu[i], atol=1e-2)
