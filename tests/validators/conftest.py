"""Fixtures of the validator tests: the demo dataset annotated, then augmented, once per session.

Same fixed paths as tests/augment/conftest.py, so a session running both directories
builds them once.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from annotators.annotate import AnnotateConfig, annotate
from rrs.augment import AugmentConfig, augment


def shared(tmp_path_factory: pytest.TempPathFactory, name: str) -> Path:
    """A fixed path in the session's base temp dir (shared by both test directories)."""
    base = tmp_path_factory.getbasetemp() / "rrs_shared"
    base.mkdir(exist_ok=True)
    return base / name


@pytest.fixture(scope="session")
def labelled(demo_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The demo dataset annotated with the tabletop registry."""
    out = shared(tmp_path_factory, "labelled")
    if not out.exists():
        annotate(AnnotateConfig(src=demo_dataset, out=out, registry="tabletop", progress=False))
    return out


@pytest.fixture(scope="session")
def augmented(labelled: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``labelled`` augmented with RRS label sets (K = 4, seed 0, one worker)."""
    out = shared(tmp_path_factory, "augmented")
    if not out.exists():
        augment(AugmentConfig(src=labelled, out=out, progress=False))
    return out
