"""A fitted surrogate of grasp success over the controls, for sensitivity analysis on a dense design.

Additive logistic regression on the bins: logit p = b + sum_i w_i[bin_i], the 68 one-hot bin
features of Table I, L2-penalised, fitted by L-BFGS (deterministic). Interactions in p arise from the
sigmoid only; any other callable (design matrix -> probabilities) can be used in its place.
"""
from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional as F

from .controls import BINS, values_to_bins

OFFSETS = np.cumsum((0,) + BINS[:-1])


def features(values: np.ndarray) -> np.ndarray:
    """Design matrix (rows, 6) -> one-hot bins (rows, 68)."""
    bins = values_to_bins(np.asarray(values, dtype=float))
    x = np.zeros((len(bins), sum(BINS)), dtype=np.float32)
    x[np.arange(len(bins))[:, None], bins + OFFSETS] = 1.0
    return x


class LogisticSurrogate:
    """Callable: design matrix (rows, 6) -> predicted success probability (rows,)."""

    def __init__(self, weights: np.ndarray, bias: float) -> None:
        self.weights, self.bias = weights, bias

    def __call__(self, values: np.ndarray) -> np.ndarray:
        z = features(values).astype(float) @ self.weights + self.bias
        return 1.0 / (1.0 + np.exp(-z))


def fit_surrogate(values: np.ndarray, success: np.ndarray, l2: float = 1e-3) -> LogisticSurrogate:
    """Fit to trials (values (n, 6), success (n,) 0/1; NaN outcomes, i.e. unlabelled, are ignored)."""
    success = np.asarray(success, dtype=float)
    keep = np.isfinite(success)
    if len(np.unique(success[keep])) < 2:
        raise ValueError("the outcomes are all equal: a surrogate cannot be fitted")
    x = torch.from_numpy(features(np.asarray(values)[keep])).double()
    y = torch.from_numpy(success[keep])
    w = torch.zeros(x.shape[1], dtype=torch.float64, requires_grad=True)
    b = torch.zeros((), dtype=torch.float64, requires_grad=True)
    optimizer = torch.optim.LBFGS([w, b], max_iter=500, tolerance_grad=1e-9, line_search_fn="strong_wolfe")

    def closure() -> torch.Tensor:
        optimizer.zero_grad()
        loss = F.binary_cross_entropy_with_logits(x @ w + b, y) + l2 * (w**2).sum()
        loss.backward()
        return loss

    optimizer.step(closure)
    return LogisticSurrogate(w.detach().numpy().copy(), float(b.detach()))
