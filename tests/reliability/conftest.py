"""Fixtures of the bad-input suite: copies of the shared small datasets, damaged copies,
and a hash of every file under a folder (inputs must never change)."""

from __future__ import annotations

import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import reliability_cases as corrupt  # noqa: E402


@pytest.fixture(scope="session")
def damaged(
    tmp_path_factory: pytest.TempPathFactory, demo_dataset: Path, labelled: Path
) -> Callable[[str, str], tuple[Path, str]]:
    """``damaged(base, corruption)`` -> (root of a damaged copy, text its error must name).

    ``base`` is ``"demo"`` (unlabelled) or ``"labelled"``; each copy is made once.
    """
    bases = {"demo": demo_dataset, "labelled": labelled}
    cache: dict[tuple[str, str], tuple[Path, str]] = {}
    table = {
        **corrupt.CORRUPTIONS,
        **corrupt.LABELLED_CORRUPTIONS,
        "malformed_subtasks": corrupt.malformed_subtasks,
    }

    def make(base: str, name: str) -> tuple[Path, str]:
        if (base, name) not in cache:
            root = tmp_path_factory.mktemp(f"{base}-{name}") / bases[base].name
            shutil.copytree(bases[base], root)
            cache[(base, name)] = (root, table[name](root))
        return cache[(base, name)]

    return make


@pytest.fixture(scope="module")
def sandbox(
    tmp_path_factory: pytest.TempPathFactory, demo_dataset: Path, labelled: Path, augmented: Path
) -> Path:
    """``inputs/{demo,labelled,augmented}`` copies, plus ``inputs/bags`` (an MCAP-shaped
    file and a mapping file): a command that wrongly deletes an input destroys a copy."""
    root = tmp_path_factory.mktemp("sandbox")
    for name, src in (("demo", demo_dataset), ("labelled", labelled), ("augmented", augmented)):
        shutil.copytree(src, root / "inputs" / name)
    bags = root / "inputs" / "bags"
    bags.mkdir()
    (bags / "run.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(64))
    (bags / "mapping.yaml").write_text("fps: 20\n")
    return root
