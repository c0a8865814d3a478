"""Fitted surrogates of grasp success over the controls, for sensitivity analysis on a dense design.

- additive (`fit_surrogate`): logistic regression on the bins, logit p = b + sum_i w_i[bin_i], the 68 one-hot bin
  features of Table I, L2-penalised, fitted by L-BFGS (deterministic). Interactions in p arise from the sigmoid
  only, so its S2 are about zero by construction and Eqn. 2, which scores interactions, sees none.
- pairwise (`fit_pairwise_surrogate`): the same plus, for every pair of controls, products of a few smooth
  functions of each (`pair_basis`), its penalty chosen by cross-validation.
Any other callable (design matrix -> probabilities) can be used in their place.
"""
from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional as F

from .controls import BINS, CONTROLS, values_to_bins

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
    w, b = _fit_logistic(features(np.asarray(values)[keep]), success[keep], l2)
    return LogisticSurrogate(w, b)


def pair_basis(values: np.ndarray) -> list[np.ndarray]:
    """Per control, a few smooth functions of its value (rows, m_i) for the pairwise terms: theta's first two
    harmonics (it is an angle), mode's one-hot, and for the others the scaled value u in [-1, 1] and u^2 - 1/3."""
    values = np.asarray(values, dtype=float)
    out = []
    for i, c in enumerate(CONTROLS):
        v = values[:, i]
        if c.name == "theta":
            out.append(np.stack([np.cos(v), np.sin(v), np.cos(2 * v), np.sin(2 * v)], axis=1))
        elif c.discrete:
            out.append(np.eye(c.bins)[v.astype(int)])
        else:
            u = 2.0 * (v - c.low) / (c.high - c.low) - 1.0
            out.append(np.stack([u, u * u - 1.0 / 3.0], axis=1))
    return out


def pair_features(values: np.ndarray) -> np.ndarray:
    """One-hot bins (68) and, for every pair of controls, the products of their basis functions."""
    basis = pair_basis(values)
    pairs = [(a[:, :, None] * b[:, None, :]).reshape(len(a), -1)
             for i, a in enumerate(basis) for b in basis[i + 1:]]
    return np.concatenate([features(values), *pairs], axis=1).astype(np.float32)


class PairwiseSurrogate:
    """Callable: design matrix (rows, 6) -> success probability (rows,) of a logistic model with pairwise terms,
    so that its Sobol S2 can be non-zero (the additive surrogate's are zero but for the sigmoid's curvature)."""

    def __init__(self, weights: np.ndarray, bias: float, l2: float) -> None:
        self.weights, self.bias, self.l2 = weights, bias, l2

    def __call__(self, values: np.ndarray) -> np.ndarray:
        z = pair_features(values).astype(float) @ self.weights + self.bias
        return 1.0 / (1.0 + np.exp(-z))


def _fit_logistic(x: np.ndarray, y: np.ndarray, l2: float) -> tuple[np.ndarray, float]:
    xt, yt = torch.from_numpy(x).double(), torch.from_numpy(y).double()
    w = torch.zeros(x.shape[1], dtype=torch.float64, requires_grad=True)
    b = torch.zeros((), dtype=torch.float64, requires_grad=True)
    optimizer = torch.optim.LBFGS([w, b], max_iter=500, tolerance_grad=1e-9, line_search_fn="strong_wolfe")

    def closure() -> torch.Tensor:
        optimizer.zero_grad()
        loss = F.binary_cross_entropy_with_logits(xt @ w + b, yt) + l2 * (w**2).sum()
        loss.backward()
        return loss

    optimizer.step(closure)
    return w.detach().numpy().copy(), float(b.detach())


PAIRWISE_L2 = (1e-3, 3e-3, 1e-2, 3e-2, 1e-1)  # the penalties cross-validation chooses from
FOLDS = 5


def fit_pairwise_surrogate(values: np.ndarray, success: np.ndarray, seed: int = 0) -> PairwiseSurrogate:
    """Fit the pairwise model to trials (NaN outcomes ignored), its L2 penalty chosen from PAIRWISE_L2 by 5-fold
    cross-validated log loss (folds drawn with `seed`), so that interactions the data do not support shrink away."""
    success = np.asarray(success, dtype=float)
    keep = np.isfinite(success)
    y = success[keep]
    if len(np.unique(y)) < 2:
        raise ValueError("the outcomes are all equal: a surrogate cannot be fitted")
    x = pair_features(np.asarray(values)[keep])
    fold = np.random.default_rng(seed).permutation(len(y)) % FOLDS

    def cv_loss(l2: float) -> float:
        total = 0.0
        for k in range(FOLDS):
            w, b = _fit_logistic(x[fold != k], y[fold != k], l2)
            p = np.clip(1.0 / (1.0 + np.exp(-(x[fold == k].astype(float) @ w + b))), 1e-9, 1 - 1e-9)
            total -= float(np.sum(y[fold == k] * np.log(p) + (1 - y[fold == k]) * np.log(1 - p)))
        return total

    l2 = min(PAIRWISE_L2, key=cv_loss)
    w, b = _fit_logistic(x, y, l2)
    return PairwiseSurrogate(w, b, l2)


SURROGATES = {"additive": fit_surrogate, "pairwise": fit_pairwise_surrogate}  # name -> (values, success) -> model


def fit(kind: str, values: np.ndarray, success: np.ndarray):
    """The surrogate of that kind fitted to the trials; ValueError for an unknown kind."""
    if kind not in SURROGATES:
        raise ValueError(f"unknown surrogate {kind!r}; surrogates are {', '.join(SURROGATES)}")
    return SURROGATES[kind](values, success)
