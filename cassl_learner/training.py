"""Training one curriculum stage: fine-tune on the aggregated data, the newest stage sampled 2.5x.

The loop, top to bottom: split the objects into train and validation, build (or take) the model, then
each epoch draw len(train) examples with replacement (weight new_weight for the newest stage's
examples, 1 for older ones), turn them by random theta bins when `rotate_theta` is set (cassl_learner.augment),
take Adam steps on the Eqn. 3 loss, and score the validation set; with `keep_best`, the weights of the epoch
with the lowest validation loss are the result (for a fine-tune, the starting weights count as epoch 0). With
`members` K > 1 the same loop trains K networks with seeds seed .. seed + K - 1 (each fine-tuning its own copy of
the previous model, or its member of a previous ensemble) and returns their Ensemble.
"""
from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import torch
from torch.nn import functional as F

from .augment import rotate_theta
from .datasets import DatasetError, TrialDataset
from .network import Ensemble, NetworkConfig, PolicyNet, applied_loss


@dataclass(frozen=True)
class TrainConfig:
    """Hyperparameters of a stage (paper: Adam, lr 1e-4, 15-20 epochs, new data 2.5x)."""

    network: NetworkConfig = field(default_factory=NetworkConfig)
    epochs: int = 15
    batch_size: int = 64
    lr: float = 1e-4
    new_weight: float = 2.5
    val_fraction: float = 0.2
    seed: int = 0
    device: str = "cpu"
    rotate_theta: bool = False
    members: int = 1  # networks trained with seeds seed, seed + 1, ... and answering as one (an Ensemble)
    keep_best: bool = False  # return the weights of the epoch with the lowest validation loss (a fine-tune's start too)

    def __post_init__(self) -> None:
        if self.members < 1:
            raise ValueError(f"members must be at least 1, got {self.members}")
        if self.rotate_theta and self.network.head == "joint":
            raise ValueError("rotate_theta turns the marginal heads' theta labels; the joint head has none")

    def to_dict(self) -> dict:
        """The fields as JSON values; `rotate_theta`, `members` and `keep_best` only when set, so the digests of
        configs made before they existed stay as they were."""
        d = {**asdict(self), "network": self.network.to_dict()}
        if not self.rotate_theta:
            del d["rotate_theta"]
        if self.members == 1:
            del d["members"]
        if not self.keep_best:
            del d["keep_best"]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "TrainConfig":
        return cls(**{**d, "network": NetworkConfig.from_dict(d["network"])})


def split_by_object(objects: np.ndarray, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Train and validation example indices; every object's examples fall on one side."""
    names = np.unique(objects)
    n_val = int(round(val_fraction * len(names)))
    if val_fraction > 0 and len(names) > 1:
        n_val = min(max(n_val, 1), len(names) - 1)
    val_names = np.random.default_rng(seed).permutation(names)[:n_val]
    is_val = np.isin(objects, val_names)
    return np.flatnonzero(~is_val), np.flatnonzero(is_val)


def draw_epoch(stages: np.ndarray, new_weight: float, generator: torch.Generator) -> np.ndarray:
    """len(stages) example indices drawn with replacement; the newest stage's examples weigh new_weight, others 1."""
    weights = torch.where(torch.from_numpy(stages == stages.max()), new_weight, 1.0).double()
    return torch.multinomial(weights, len(stages), replacement=True, generator=generator).numpy()


def _batch(data: TrialDataset, index: np.ndarray, device: str) -> tuple[torch.Tensor, ...]:
    return (torch.from_numpy(data.images[index]).to(device), torch.from_numpy(data.bins[index]).to(device),
            torch.from_numpy(data.success[index]).to(device))


def _augmented_batch(data: TrialDataset, index: np.ndarray, device: str,
                     rng: np.random.Generator) -> tuple[torch.Tensor, ...]:
    images, bins, mask = rotate_theta(data.images[index], data.bins[index], rng)
    return (torch.from_numpy(images).to(device), torch.from_numpy(bins).to(device),
            torch.from_numpy(data.success[index]).to(device), torch.from_numpy(mask).to(device))


def model_loss(model: PolicyNet, applied: torch.Tensor, success: torch.Tensor,
               mask: torch.Tensor | None = None) -> torch.Tensor:
    """The training loss of the applied bins' logits (PolicyNet.applied_logits): Eqn. 3 over the marginal heads,
    or the joint head's cross-entropy of the applied vector."""
    if model.config.head == "joint":
        return F.binary_cross_entropy_with_logits(applied[:, 0], success)
    return applied_loss(applied, success, mask)


def evaluate(model: PolicyNet, data: TrialDataset, batch_size: int = 256, device: str = "cpu") -> dict:
    """Mean loss and accuracy of the applied bins' predictions (p > 0.5 vs the outcome), over all six controls."""
    model.eval()
    loss, correct, n = 0.0, 0, len(data)
    with torch.inference_mode():
        for start in range(0, n, batch_size):
            images, bins, success = _batch(data, np.arange(start, min(start + batch_size, n)), device)
            applied = model.applied_logits(images, bins)
            loss += float(model_loss(model, applied, success)) * len(images)
            correct += int(((applied > 0).float() == success.unsqueeze(1)).sum())
    return {"loss": loss / n, "accuracy": correct / (n * len(data.bins[0]))}


def train_stage(
    data: TrialDataset, config: TrainConfig, model: PolicyNet | Ensemble | None = None, pretrained: bool = True,
    on_epoch: Callable[[dict], None] | None = None,
) -> tuple[PolicyNet | Ensemble, list[dict]]:
    """Train (or fine-tune `model`) on aggregated data whose newest stage is max(data.stages).

    Returns the model and one dict per epoch (train loss; val loss and accuracy when there is a split; for an
    ensemble every member's epochs in turn, each dict with its `member`); `on_epoch` gets each epoch's dict as
    soon as it is done (for progress output)."""
    if config.members > 1:
        return _train_ensemble(data, config, model, pretrained, on_epoch)
    if isinstance(model, Ensemble):
        raise ValueError(f"model is an ensemble of {len(model.members)}, config asks for one network")
    if len(data) == 0:
        raise DatasetError("no training trials")
    if len(np.unique(data.success)) < 2:
        word = "succeeded" if data.success[0] else "failed"
        raise DatasetError(f"all {len(data)} training trials {word}: nothing to learn from")
    torch.manual_seed(config.seed)
    rng = torch.Generator().manual_seed(config.seed)
    turns = np.random.default_rng(config.seed)
    train_idx, val_idx = split_by_object(data.objects, config.val_fraction, config.seed)
    train, val = data.subset(train_idx), data.subset(val_idx)
    model_given = model is not None
    if model is None:
        model = PolicyNet(config.network, pretrained=pretrained)
    elif model.config != config.network:
        raise ValueError(f"model is {model.config}, config asks for {config.network}")
    model.to(config.device)
    optimizer = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=config.lr)

    history = []
    best = None  # (validation loss, weights) with keep_best
    if config.keep_best and len(val) and model_given:
        best = (evaluate(model, val, device=config.device)["loss"], copy.deepcopy(model.state_dict()))
    for epoch in range(config.epochs):
        model.train()
        draws = draw_epoch(train.stages, config.new_weight, rng)
        total = 0.0
        for start in range(0, len(draws), config.batch_size):
            index = draws[start : start + config.batch_size]
            if len(index) < 2:  # batch norm needs two examples
                continue
            if config.rotate_theta:
                images, bins, success, mask = _augmented_batch(train, index, config.device, turns)
            else:
                (images, bins, success), mask = _batch(train, index, config.device), None
            loss = model_loss(model, model.applied_logits(images, bins), success, mask)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(index)
        row = {"epoch": epoch, "train_loss": total / len(draws)}
        if len(val):
            row.update({f"val_{k}": v for k, v in evaluate(model, val, device=config.device).items()})
            if config.keep_best and (best is None or row["val_loss"] < best[0]):
                best, row["kept"] = (row["val_loss"], copy.deepcopy(model.state_dict())), True
        history.append(row)
        if on_epoch is not None:
            on_epoch(row)
    if best is not None:
        model.load_state_dict(best[1])
    return model, history


def _train_ensemble(data: TrialDataset, config: TrainConfig, model: PolicyNet | Ensemble | None, pretrained: bool,
                    on_epoch: Callable[[dict], None] | None) -> tuple[Ensemble, list[dict]]:
    """Member k: train_stage with seed + k, from its own copy of `model` (or its member of an ensemble)."""
    if isinstance(model, Ensemble):
        if len(model.members) != config.members:
            raise ValueError(f"model is an ensemble of {len(model.members)}, config asks for {config.members}")
        starts = list(model.members)
    else:
        starts = [model] * config.members
    members, history = [], []
    for k, start in enumerate(starts):
        member_config = replace(config, members=1, seed=config.seed + k)
        report = None if on_epoch is None else (lambda row, k=k: on_epoch({**row, "member": k}))
        member, rows = train_stage(data, member_config, None if start is None else copy.deepcopy(start), pretrained,
                                   report)
        members.append(member)
        history += [{**row, "member": k} for row in rows]
    return Ensemble(members), history

