"""Fixtures of the annotator tests: the demo dataset annotated once per session."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from annotator_cases import Annotated, tree_hashes

from annotators.annotate import AnnotateConfig, annotate
from dataset_tools.lerobot_io import open_dataset


@pytest.fixture(scope="session")
def annotated(demo_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Annotated:
    before = tree_hashes(demo_dataset)
    out = tmp_path_factory.mktemp("annotated") / "demo_labelled"
    cfg = AnnotateConfig(src=demo_dataset, out=out, registry="tabletop", progress=False)
    summary = annotate(cfg)
    return Annotated(demo_dataset, out, summary, before)


@pytest.fixture(scope="session")
def labels(annotated: Annotated) -> dict[str, np.ndarray]:
    """Every non-image column of the annotated dataset as numpy arrays."""
    ds = open_dataset(annotated.out)
    cols = [k for k, v in ds.meta.features.items() if v["dtype"] not in ("image", "video")]
    table = ds.hf_dataset.select_columns(cols).with_format("numpy")[:]
    return {k: np.asarray(v) for k, v in table.items()}
