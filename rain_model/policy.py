"""``RainPolicy``: a trained RAIN checkpoint as a per-step policy.

``predict(observation, action_type, masks)`` takes one observation (images per view, state)
and the current subtask (action type, target masks per view) and returns the 16-step action
chunk, the 8 plan waypoints and the Progress Head outputs, sampling the flow with 4 Euler
steps by default. A policy trained with ``model.privileged_target`` (the diagnostic ladder's
upper bound) also reads the subtask's true interaction point from the observation, under
:data:`PRIVILEGED_TARGET`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor

from rain_model.checkpoint import load_pretrained
from rain_model.configuration_rain import PRIVILEGED_TARGET, RainConfig
from rain_model.data import IMAGE_PREFIX
from rain_model.modeling_rain import RainModel
from rrs.core.errors import ConfigError, choice_error


@dataclass(frozen=True)
class PolicyOutput:
    """One policy query.

    Attributes:
        chunk: Actions (H, A) in the dataset's action units.
        plan: Waypoints (N, 3), metres, robot base frame; the last is the interaction point.
        completion: Completion probability of the current subtask.
        distance: S_dist estimate.
        alignment: S_align estimate.
    """

    chunk: np.ndarray
    plan: np.ndarray
    completion: float
    distance: float
    alignment: float


def _image_tensor(view: str, image: Any, size: int) -> Tensor:
    """(3, size, size) float in [0, 1] from an (H, W, 3) uint8/float array or (3, H, W) tensor."""
    t = torch.as_tensor(np.asarray(image) if not isinstance(image, Tensor) else image)
    if t.dim() != 3 or 3 not in (t.shape[0], t.shape[-1]):
        raise ConfigError(f"image of view {view!r} has shape {tuple(t.shape)}; expected (H, W, 3)")
    if t.shape[0] != 3:
        t = t.permute(2, 0, 1)
    t = t.float() / 255.0 if t.dtype == torch.uint8 else t.float()
    return F.interpolate(t[None], size=(size, size), mode="bilinear", antialias=True)[0]


def _mask_tensor(mask: Any, size: int) -> Tensor:
    t = torch.as_tensor(np.asarray(mask, dtype=np.float32)).reshape(1, 1, *np.shape(mask)[:2])
    return F.interpolate(t, size=(size, size), mode="area")[0, 0]


class RainPolicy:
    """A RAIN model ready for rollouts.

    Args:
        model: The network.
        config: Its configuration (views, action types, deployment defaults).
        seed: Seed of the flow's initial noise; each call draws fresh noise from it.
    """

    def __init__(self, model: RainModel, config: RainConfig, *, seed: int = 0):
        self.model, self.config = model.eval(), config
        self.device = next(model.parameters()).device
        self.generator = torch.Generator(device=self.device).manual_seed(seed)

    @classmethod
    def from_pretrained(
        cls, directory: str | Path, *, device: str = "cpu", seed: int = 0
    ) -> RainPolicy:
        """Load a directory written by ``rain_model.fit`` (or ``save_pretrained``)."""
        model, config = load_pretrained(directory, device=device)
        return cls(model, config, seed=seed)

    def action_index(self, action_type: str | int) -> int:
        """Index of an action type given by name or index."""
        names = self.config.model.action_types
        if isinstance(action_type, str):
            if action_type not in names:
                raise choice_error("action_type", action_type, names)
            return names.index(action_type)
        if not 0 <= int(action_type) < len(names):
            raise choice_error("action_type", action_type, range(len(names)))
        return int(action_type)

    def _inputs(
        self, observation: Mapping[str, Any], masks: Mapping[str, Any] | None
    ) -> tuple[Tensor, Tensor, Tensor]:
        """Batched images (1, V, 3, S, S), mask grids (1, V, S, S) and state (1, S)."""
        mc, size = self.config.model, self.config.model.encoder.image_size
        masks = dict(masks or {})
        unknown = sorted(set(masks) - set(mc.views))
        if unknown:
            raise ConfigError(f"masks for unknown view(s) {unknown}; views: {list(mc.views)}")
        images, grids = [], []
        masked = mc.views if mc.mask_views is None else mc.mask_views
        for v in mc.views:
            img = observation.get(IMAGE_PREFIX + v, observation.get(v))
            if img is None:
                raise ConfigError(f"observation has no image for view {v!r}")
            images.append(_image_tensor(v, img, size))
            given = v in masks and v in masked  # an RGB-only view's mask is always empty
            grids.append(_mask_tensor(masks[v], size) if given else torch.zeros(size, size))
        state = torch.as_tensor(np.asarray(observation["observation.state"], np.float32))
        if state.shape != (mc.state_dim,):
            raise ConfigError(
                f"observation.state has shape {tuple(state.shape)}; expected ({mc.state_dim},)"
            )
        return (
            torch.stack(images)[None].to(self.device),
            torch.stack(grids)[None].to(self.device),
            state[None].to(self.device),
        )

    @property
    def needs_target_point(self) -> bool:
        """Whether observations must carry :data:`PRIVILEGED_TARGET`."""
        return self.config.model.privileged_target

    def _target(self, observation: Mapping[str, Any]) -> Tensor | None:
        if not self.needs_target_point:
            return None
        if PRIVILEGED_TARGET not in observation:
            raise ConfigError(f"this policy was trained with model.privileged_target: the "
                              f"observation needs {PRIVILEGED_TARGET!r} (3,), m")  # fmt: skip
        point = np.asarray(observation[PRIVILEGED_TARGET], np.float32).reshape(1, 3)
        return torch.as_tensor(point, device=self.device)

    @torch.no_grad()
    def progress(
        self,
        observation: Mapping[str, Any],
        action_type: str | int,
        masks: Mapping[str, Any] | None = None,
    ) -> float:
        """Completion probability of the current subtask (Progress Head only, no flow)."""
        images, grids, state = self._inputs(observation, masks)
        types = torch.tensor([self.action_index(action_type)], device=self.device)
        progress = self.model.predict_progress(images, grids, state, types,
                                               self._target(observation))  # fmt: skip
        return float(progress.completion[0])

    @torch.no_grad()
    def predict(
        self,
        observation: Mapping[str, Any],
        action_type: str | int,
        masks: Mapping[str, Any] | None = None,
        *,
        flow_steps: int | None = None,
        seed: int | None = None,
    ) -> PolicyOutput:
        """Chunk, plan and progress for one observation.

        Args:
            observation: ``observation.state`` (S,) and, per view, an image under
                ``observation.images.<view>`` (or the bare view name).
            action_type: Name or index in the model's action-type vocabulary.
            masks: Target mask (H, W) per view name; a view without one, or one the model
                reads as RGB only (``model.mask_views``), gets an empty mask.
            flow_steps: Euler steps (default ``deploy.flow_steps``, 4).
            seed: Seed of this call's initial noise (default: the policy's generator).
        """
        images, grids, state = self._inputs(observation, masks)
        gen = self.generator
        if seed is not None:
            gen = torch.Generator(device=self.device).manual_seed(seed)
        pred = self.model.predict(
            images,
            grids,
            state,
            torch.tensor([self.action_index(action_type)], device=self.device),
            steps=flow_steps or self.config.deploy.flow_steps,
            generator=gen,
            target=self._target(observation),
        )
        return PolicyOutput(
            chunk=pred.chunk[0].cpu().numpy(),
            plan=pred.plan[0].cpu().numpy(),
            completion=float(pred.progress.completion[0]),
            distance=float(pred.progress.distance[0]),
            alignment=float(pred.progress.alignment[0]),
        )
