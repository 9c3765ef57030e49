"""The ablation's training step: ``rrs train``, or the same run in-process when it must be.

``rain_model.data.RainDataset`` compares every logical shape in ``meta/rain/`` with the
stored feature's size, and the demo scene stores its ``H x W x 1`` segmentation maps
replicated in 3 channels (``meta/rain`` extra ``segmentation_storage``), so the check
refuses the demo datasets. Until that check skips image features, :func:`train_variant`
runs :func:`rain_model.fit` in-process on a dataset view that leaves the segmentation
shapes out of the check (nothing else changes: same config, seed, steps and output); when
the check passes it runs the ``rrs train`` command itself.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

SEG_PREFIX = "label.segmentation."


def needs_workaround(dataset: str) -> bool:
    """Whether ``RainDataset`` refuses ``dataset`` only for its segmentation shapes."""
    from rain_model.data import RainDataset
    from rrs.errors import DatasetError

    try:
        RainDataset(dataset, image_size=32)
    except DatasetError as exc:
        return SEG_PREFIX in str(exc)
    return False


def train_in_process(argv: list[str]) -> Any:
    """Run ``rrs train`` ``argv`` through :func:`rain_model.fit` with the shape workaround."""
    import torch

    from rain_model.cli import add_train_arguments, request_from_args
    from rain_model.data import RainDataset
    from rain_model.trainer import fit

    class _Dataset(RainDataset):
        def _check_shapes(self, features: dict[str, Any]) -> None:
            shapes = self.meta.shapes
            self.meta.shapes = {k: v for k, v in shapes.items() if not k.startswith(SEG_PREFIX)}
            try:
                super()._check_shapes(features)
            finally:
                self.meta.shapes = shapes

    parser = argparse.ArgumentParser(prog="rrs train")
    add_train_arguments(parser)
    req = request_from_args(parser.parse_args(argv[1:]))
    cfg = req.to_config()
    torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "1")))
    ds = _Dataset(req.dataset, views=cfg.model.views or None,
                  image_size=cfg.model.encoder.image_size,
                  rrs_probability=cfg.train.rrs_probability)  # fmt: skip
    result = fit(ds, cfg, output_dir=req.output_dir, overwrite=req.overwrite,
                 device=req.device, progress=False)  # fmt: skip
    if req.json_path:
        summary = {
            "output_dir": str(result.output_dir),
            "preset": req.preset,
            "steps": result.steps,
            "finished": result.finished,
            "last_losses": result.last_losses,
            "in_process_workaround": True,
        }
        Path(req.json_path).write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return result
