"""Inference: sample patches inside an object's box, one batched forward pass, choose patch and bins.

Patch rule: each patch is scored by the mean over the six controls of its best bin's success
probability (mean_i max_j p_ij), i.e. how good its greedy grasp looks; the highest score wins (first
on ties). The samplers then pick bins from that patch's probabilities (greedy: argmax per control).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from .network import PolicyNet
from .patches import Box, box_centre, extract_patches, patch_side, sample_centres
from .samplers import Choice, greedy

N_PATCHES = 150


@dataclass(frozen=True)
class Inference:
    """Per-patch centres (n, 2) and probabilities (one (n, bins_i) array per control); the chosen patch."""

    centres: np.ndarray
    probs: tuple[np.ndarray, ...]
    best: int

    @property
    def centre(self) -> tuple[int, int]:
        """Chosen patch centre, full-image pixels (x_G, y_G)."""
        return int(self.centres[self.best, 0]), int(self.centres[self.best, 1])

    @property
    def patch_probs(self) -> tuple[np.ndarray, ...]:
        """The chosen patch's per-bin probabilities, for the samplers."""
        return tuple(p[self.best] for p in self.probs)

    def greedy(self) -> Choice:
        """The chosen patch's best bin per control."""
        return greedy(self.patch_probs)


def predict(model: PolicyNet, images: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per-bin success probabilities of uint8 images (n, S, S, 3), in eval mode, one forward pass."""
    model.eval()
    device = next(model.parameters()).device
    with torch.inference_mode():
        logits = model(torch.from_numpy(np.ascontiguousarray(images)).to(device))
    return tuple(torch.sigmoid(z).cpu().numpy() for z in logits)


def infer(
    model: PolicyNet,
    image: np.ndarray,
    box: Box,
    rng: np.random.Generator,
    n_patches: int = N_PATCHES,
    patch_scale: float = 1.0,
) -> Inference:
    """Score n_patches patches sampled inside box of an HxWx3 uint8 image and pick the best (a network with
    `centre_patch` scores the box's centre alone)."""
    centres = box_centre(box) if model.config.centre_patch else sample_centres(box, n_patches, rng)
    size = model.config.input_size
    side = patch_side(box, patch_scale, model.config.patch_px)
    probs = predict(model, extract_patches(image, centres, side, size))
    score = np.mean([p.max(axis=1) for p in probs], axis=0)
    return Inference(centres, probs, int(np.argmax(score)))
