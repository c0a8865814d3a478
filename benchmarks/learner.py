"""Learner benchmark: 150-patch inference latency and training throughput per trunk, printed as JSON.

Each trunk runs at its default input size (network.TRUNKS) on the CPU, and on CUDA when
available. Inference: `infer` on a 640x480 image (patch sampling, cropping, resizing, one batched
forward pass); the forward pass alone is reported too. Training: Adam steps on the Eqn. 3 loss,
batch 64. Usage: python benchmarks/learner.py [--threads N] [--trunks compact,alexnet,...]
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np
import torch

from cassl_learner.controls import BINS
from cassl_learner.inference import N_PATCHES, infer, predict
from cassl_learner.network import TRUNKS, NetworkConfig, PolicyNet, grasp_loss

BATCH = 64


def _sync(device: str) -> None:
    if device == "cuda":
        torch.cuda.synchronize()


def _median_seconds(fn, reps: int, device: str) -> float:
    fn()  # warm-up
    times = []
    for _ in range(reps):
        _sync(device)
        start = time.perf_counter()
        fn()
        _sync(device)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def bench(trunk: str, device: str, reps: int) -> dict:
    size = TRUNKS[trunk].input_size
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    model = PolicyNet(NetworkConfig(trunk=trunk, input_size=size)).to(device)
    image = rng.integers(0, 255, (480, 640, 3), dtype=np.uint8)
    patches = rng.integers(0, 255, (N_PATCHES, size, size, 3), dtype=np.uint8)
    infer_s = _median_seconds(lambda: infer(model, image, (250, 180, 120, 100), np.random.default_rng(1)), reps, device)
    forward_s = _median_seconds(lambda: predict(model, patches), reps, device)

    model.train()
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-4)
    images = torch.from_numpy(rng.integers(0, 255, (BATCH, size, size, 3), dtype=np.uint8)).to(device)
    bins = torch.stack([torch.randint(n, (BATCH,)) for n in BINS], dim=1).to(device)
    success = torch.randint(0, 2, (BATCH,)).float().to(device)

    def step() -> None:
        loss = grasp_loss(model(images), bins, success)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    step_s = _median_seconds(step, reps, device)
    return {
        "trunk": trunk, "device": device, "input_px": size, "patches": N_PATCHES,
        "parameters": sum(p.numel() for p in model.parameters()),
        "inference_150_ms": round(1000 * infer_s, 1), "forward_150_ms": round(1000 * forward_s, 1),
        "train_images_per_s": round(BATCH / step_s, 1), "train_batch": BATCH,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2, help="torch CPU threads (default 2)")
    parser.add_argument("--trunks", default=",".join(TRUNKS), help="comma-separated trunks")
    parser.add_argument("--reps", type=int, default=5, help="timed repetitions (median reported)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    devices = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])
    results = [bench(t, d, args.reps) for d in devices for t in args.trunks.split(",")]
    print(json.dumps({
        "torch": torch.__version__, "cpu_threads": args.threads, "machine": platform.processor() or platform.machine(),
        "cuda": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None, "results": results,
    }, indent=2))


if __name__ == "__main__":
    main()
