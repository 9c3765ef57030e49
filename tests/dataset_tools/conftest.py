"""Recordings written with the mcap-ros2-support writer, and the datasets imported from them."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from mcap_cases import MAIN_BAG, mapping  # noqa: E402

from dataset_tools.bag_synth import SynthRecord, write_bag  # noqa: E402
from dataset_tools.mcap_import import ImportSummary, import_mcap  # noqa: E402


@pytest.fixture(scope="session")
def main_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, SynthRecord]:
    """:data:`MAIN_BAG` on disk and the stamps it holds."""
    path = tmp_path_factory.mktemp("bags") / "main.mcap"
    return path, write_bag(path, MAIN_BAG)


@pytest.fixture(scope="session")
def imported(main_bag: tuple[Path, SynthRecord], tmp_path_factory: pytest.TempPathFactory
             ) -> tuple[Path, ImportSummary]:  # fmt: skip
    """:data:`MAIN_BAG` imported with :func:`mapping`."""
    out = tmp_path_factory.mktemp("imported") / "ds"
    return out, import_mcap([main_bag[0]], mapping(), out=out, progress=False)
