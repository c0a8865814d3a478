"""Train a policy checkpoint on the trial records in bags: `cassl train BAGS... --out model.pt`.

Trains on every labelled trial of /cassl/trials except evaluation trials (GraspTrial.PHASE_EVALUATION), of
stages 0..K (--stage K; default: the highest stage in the bags), with the newest stage's trials drawn
2.5x as often as older ones (paper section IV). --init fine-tunes a previous checkpoint (its network is
kept); otherwise a new network (--trunk, --input-size) starts from scratch. Validation is split by
object. Prints the data, every epoch's losses and the validation accuracy, and writes the checkpoint
(config, data digest, stage and curriculum order: --order, else the --init checkpoint's).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cassl.bag.trials import load_trials
from cassl.cli import integer, positive
from cassl_base.codes import Phase
from cassl_base.errors import ConfigError
from cassl_learner.controls import NAMES

TRUNKS = ("compact", "alexnet", "efficientnet_lite0")
STAGES = len(NAMES)  # stages 0 (the batch) to 6, one per control


def torch_device(text: str) -> str:
    """A --device argument: a torch device this machine has (cpu; cuda, cuda:N where CUDA is available)."""
    if text == "cpu":
        return text
    import torch

    try:
        device = torch.device(text)
    except (RuntimeError, ValueError):
        raise argparse.ArgumentTypeError(f"takes a torch device (cpu, cuda, cuda:N), not '{text}'") from None
    if device.type == "cuda" and not torch.cuda.is_available():
        raise argparse.ArgumentTypeError(f"'{text}': CUDA is not available on this machine (use cpu)")
    if device.type == "cuda" and device.index is not None and device.index >= torch.cuda.device_count():
        raise argparse.ArgumentTypeError(f"'{text}': this machine has {torch.cuda.device_count()} CUDA device(s), "
                                         f"cuda:0..cuda:{torch.cuda.device_count() - 1}")
    if device.type not in ("cpu", "cuda"):
        raise argparse.ArgumentTypeError(f"takes cpu or a CUDA device (cuda, cuda:N), not '{text}'")
    return text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bags", type=Path, nargs="+", help="rosbag2 bags holding /cassl/trials")
    parser.add_argument("--out", type=Path, required=True, help="checkpoint to write")
    parser.add_argument("--trunk", choices=TRUNKS, help="network trunk of a new model (default compact)")
    parser.add_argument("--input-size", type=integer(32, what="a patch size in px, at least 32"),
                        help="patch size in px (default: the trunk's)")
    parser.add_argument("--epochs", type=integer(1), default=15, help="epochs (paper: 15-20)")
    parser.add_argument("--stage", type=integer(0, STAGES, what=f"a stage 0..{STAGES} (0: the batch)"),
                        help=f"stage K, 0..{STAGES}: train on stages 0..K, K newest (default: highest)")
    parser.add_argument("--init", type=Path, help="checkpoint to fine-tune (the previous stage's model)")
    parser.add_argument("--order", help="curriculum order to record, comma-separated control names")
    parser.add_argument("--lr", type=positive, default=1e-4, help="Adam learning rate")
    parser.add_argument("--batch-size", type=integer(2), default=64, help="minibatch size")
    parser.add_argument("--seed", type=int, default=0, help="seed of the initial weights, the split and the batches")
    parser.add_argument("--keep-best", action="store_true",
                        help="return the epoch with the lowest validation loss (for --init, its weights count too)")
    parser.add_argument("--members", type=integer(1), default=1,
                        help="networks trained with seeds SEED, SEED+1, ... that answer as one (an ensemble: the "
                             "mean of their probabilities); with --init, each fine-tunes its own copy (or member)")
    parser.add_argument("--device", type=torch_device, default="cpu", help="torch device: cpu, cuda or cuda:N")


def run(args: argparse.Namespace) -> int:
    from cassl_learner.checkpoints import CheckpointError, load_checkpoint, save_checkpoint
    from cassl_learner.curriculum import fixed_order
    from cassl_learner.datasets import DatasetError, build_dataset
    from cassl_learner.network import TRUNKS, NetworkConfig
    from cassl_learner.training import TrainConfig, train_stage

    model, order = None, ()
    try:
        if args.init:
            previous = load_checkpoint(args.init, device=args.device)
            network, model, order = previous.train.network, previous.model, previous.curriculum
            if (args.trunk or network.trunk) != network.trunk or (args.input_size or network.input_size) \
                    != network.input_size:
                raise ConfigError(f"--init {args.init} is a {network.trunk} network at {network.input_size} px; "
                                  "leave out --trunk and --input-size or give the same")
        else:
            trunk = args.trunk or "compact"
            network = NetworkConfig(trunk, args.input_size or TRUNKS[trunk].input_size)
        if args.order:
            order = fixed_order(args.order.split(",")).order
    except ValueError as e:  # CheckpointError, a bad network or order
        raise ConfigError(str(e)) from None

    records = [r for r in load_trials(args.bags) if r.phase != Phase.EVALUATION]
    if not records:
        raise ConfigError("no training trials (only evaluation trials, or none) in the bags")
    stage = max(r.stage for r in records) if args.stage is None else args.stage
    records = [r for r in records if r.stage <= stage]
    config = TrainConfig(network, epochs=args.epochs, batch_size=args.batch_size, lr=args.lr, seed=args.seed,
                         device=args.device, members=args.members, keep_best=args.keep_best)
    try:
        data = build_dataset(records, network.input_size, patch_px=network.patch_px)
        print(f"training stage {stage} on {len(data)} labelled trials of {len(set(data.objects))} objects "
              f"(success rate {data.success.mean():.1%}, {int((data.stages == data.stages.max()).sum())} of the "
              f"newest stage {data.stages.max()}): {network.trunk} {network.input_size} px, {args.epochs} epochs"
              + (f", {args.members} members" if args.members > 1 else "")
              + (f", fine-tuning {args.init}" if args.init else ""), flush=True)
        model, history = train_stage(data, config, model=model, on_epoch=lambda row: print_epoch(row, args.epochs))
    except DatasetError as e:
        raise ConfigError(str(e)) from None
    if "val_accuracy" not in history[-1]:
        print("no validation split: the trials are of one object")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    try:
        save_checkpoint(args.out, model, config, data.digest(), stage, order)
    except (OSError, CheckpointError) as e:
        raise ConfigError(f"cannot write {args.out}: {e}") from None
    print(f"wrote {args.out} (stage {stage}" + (f", curriculum [{', '.join(order)}])" if order else ")"))
    return 0


def print_epoch(row: dict, epochs: int) -> None:
    line = ("" if "member" not in row else f"member {row['member']}: ") + \
        f"epoch {row['epoch'] + 1}/{epochs}: train loss {row['train_loss']:.4f}"
    if "val_loss" in row:
        line += f", val loss {row['val_loss']:.4f}, val accuracy {row['val_accuracy']:.3f}" + \
            (" (kept)" if row.get("kept") else "")
    print(line, flush=True)
