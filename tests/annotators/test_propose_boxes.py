"""Seed boxes proposed by a detector: the real OWLv2 classes with a tiny random checkpoint,
end to end into the ``boxes.yaml`` that ``rrs annotate`` reads; a plug-in detector's low
scores are listed, not written."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from annotators.box_proposals import Detection
from annotators.owlv2_tiny import save_tiny_owlv2
from annotators.propose import ProposeConfig, propose_boxes
from annotators.registry import load_registry
from annotators.seeds import load_seeds
from dataset_tools.lerobot_io import open_dataset
from rrs.cli import main
from rrs.core.errors import ConfigError


class Fixed:
    """A plug-in detector: the image centre, confident only about cubes."""

    def detect(self, image: np.ndarray, phrases: Sequence[str]) -> list[Detection]:
        h, w = image.shape[:2]
        return [Detection(p, (w // 4, h // 4, w // 2, h // 2), 0.9 if "cube" in p else 0.05)
                for p in phrases]  # fmt: skip


def _needed(demo: Path) -> list[set[str]]:
    """Per episode, the objects its tabletop subtasks name (targets and held objects)."""
    reg, meta = load_registry("tabletop"), open_dataset(demo).meta
    out = []
    for e in range(meta.total_episodes):
        rules = reg.resolve(meta.episodes[e]["tasks"][0], episode=e)
        out.append({r.target for r in rules} | {r.held_object for r in rules if r.held_object})
    return out


def test_owlv2_proposes_a_box_per_object_and_annotate_reads_the_file(
    demo_dataset: Path, tmp_path: Path
) -> None:
    ckpt = save_tiny_owlv2(tmp_path / "owlv2")
    out = tmp_path / "boxes.yaml"
    summary = propose_boxes(ProposeConfig(dataset=demo_dataset, registry="tabletop", out=out,
                                          detector_path=str(ckpt), threshold=0.0))  # fmt: skip
    seeds = load_seeds(out)
    needed = _needed(demo_dataset)
    views = {"agentview", "wrist"}
    assert summary.boxes == len(seeds) == sum(len(n) for n in needed) * len(views)
    for e, names in enumerate(needed):
        for v in views:
            assert {s.object for s in seeds if s.episode == e and s.view == v} == names
    for s in seeds:
        x0, y0, x1, y1 = s.box
        assert 0 <= x0 < x1 <= 64 and 0 <= y0 < y1 <= 64 and s.frame == 0
    assert out.read_text().startswith("# seed boxes proposed by owlv2")
    lab = tmp_path / "lab"
    assert main(["annotate", str(demo_dataset), "--out", str(lab), "--registry", "tabletop",
                 "--boxes", str(out), "--replace-segmentation", "--quiet"]) == 0  # fmt: skip


def test_low_scores_are_listed_not_written_and_inputs_are_checked(
    demo_dataset: Path, tmp_path: Path
) -> None:
    out = tmp_path / "boxes.yaml"
    cfg = ProposeConfig(dataset=demo_dataset, registry="tabletop", out=out,
                        detector=f"{__name__}:Fixed", views=("agentview",),
                        episodes=(0,))  # fmt: skip
    summary = propose_boxes(cfg)
    seeds = load_seeds(out)
    assert {s.object for s in seeds} == {n for n in _needed(demo_dataset)[0] if "cube" in n}
    assert summary.missing and all("(0.05)" in m for m in summary.missing)
    with pytest.raises(ConfigError, match="exists; pass --overwrite"):
        propose_boxes(cfg)
    with pytest.raises(ConfigError, match=r"views \['top'\] are not cameras"):
        propose_boxes(ProposeConfig(dataset=demo_dataset, registry="tabletop",
                                    out=tmp_path / "b2.yaml", detector=f"{__name__}:Fixed",
                                    views=("top",)))  # fmt: skip
    with pytest.raises(ConfigError, match="needs --detector-path"):
        propose_boxes(ProposeConfig(dataset=demo_dataset, registry="tabletop",
                                    out=tmp_path / "b3.yaml"))  # fmt: skip
