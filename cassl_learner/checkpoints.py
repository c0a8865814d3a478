"""Policy checkpoints: torch.save of a plain dict with the weights (`state_dict`, or an ensemble's `members`),
the configs, the data digest, the train config digest, the stage and the curriculum. Loading refuses a file that
is not one, or a network that differs; a checkpoint saved before train digests were recorded loads with
train_digest None."""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import torch

from .network import Ensemble, NetworkConfig, PolicyNet
from .training import TrainConfig

FORMAT = "cassl-policy/1"


class CheckpointError(ValueError):
    """A checkpoint that is missing, corrupt, or does not match what the caller expects."""


@dataclass(frozen=True)
class Checkpoint:
    """A loaded checkpoint's model and what it records."""

    model: PolicyNet | Ensemble
    train: TrainConfig
    data_digest: str
    stage: int
    curriculum: tuple[str, ...]
    train_digest: str | None = None  # None: saved before train digests were recorded

    def trained_as(self, train: TrainConfig, data_digest: str) -> bool:
        """Whether it was trained with exactly these settings on exactly this data (unknown settings: no)."""
        return self.train_digest == train_digest(train) and self.data_digest == data_digest


def train_digest(train: TrainConfig) -> str:
    """sha256 of the whole train config (network, epochs, lr, ..., device): the settings a model was trained with."""
    return hashlib.sha256(json.dumps(train.to_dict(), sort_keys=True).encode()).hexdigest()


def save_checkpoint(
    path: str | Path, model: PolicyNet | Ensemble, train: TrainConfig, data_digest: str, stage: int,
    curriculum: tuple[str, ...],
) -> None:
    """Write a checkpoint (atomically: a temporary file renamed into place)."""
    if model.config != train.network:
        raise CheckpointError(f"model is {model.config} but the train config says {train.network}")
    members = list(model.members) if isinstance(model, Ensemble) else [model]
    if len(members) != train.members:
        raise CheckpointError(f"model has {len(members)} networks but the train config says {train.members}")
    weights = [{k: v.cpu() for k, v in m.state_dict().items()} for m in members]
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    torch.save({
        "format": FORMAT, "train": train.to_dict(), "train_digest": train_digest(train), "data_digest": data_digest,
        "stage": int(stage), "curriculum": list(curriculum),
        **({"members": weights} if isinstance(model, Ensemble) else {"state_dict": weights[0]}),
    }, tmp)
    tmp.replace(path)


def load_checkpoint(path: str | Path, expect: NetworkConfig | None = None, device: str = "cpu") -> Checkpoint:
    """Load a checkpoint; with `expect`, its network (trunk, input size, bins, ...) must match."""
    path = Path(path)
    try:
        blob = torch.load(path, map_location=device, weights_only=True)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint") from None
    except Exception as e:  # torch raises many types for a damaged file
        raise CheckpointError(f"{path}: not a readable checkpoint ({type(e).__name__})") from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a {FORMAT} checkpoint")
    try:
        train = TrainConfig.from_dict(blob["train"])
    except (KeyError, TypeError, ValueError) as e:
        raise CheckpointError(f"{path}: bad configuration ({e})") from None
    if expect is not None and train.network != expect:
        diff = [f"{k} {a!r} != {b!r}" for k, a, b in
                ((k, train.network.to_dict()[k], expect.to_dict()[k]) for k in expect.to_dict()) if a != b]
        raise CheckpointError(f"{path}: network mismatch: checkpoint vs expected: {'; '.join(diff)}")
    weights = blob["members"] if "members" in blob else [blob.get("state_dict")]
    if len(weights) != train.members:
        raise CheckpointError(f"{path}: {len(weights)} networks, but its train config says {train.members}")
    nets = [PolicyNet(train.network, pretrained=False) for _ in weights]
    try:
        for net, state in zip(nets, weights):
            net.load_state_dict(state)
    except (AttributeError, TypeError, RuntimeError) as e:
        raise CheckpointError(f"{path}: weights do not fit the network ({str(e).splitlines()[0]})") from None
    model = Ensemble(nets) if "members" in blob else nets[0]
    model.to(device).eval()
    digest = blob.get("train_digest")
    return Checkpoint(model, train, str(blob["data_digest"]), int(blob["stage"]), tuple(blob["curriculum"]),
                      None if digest is None else str(digest))
