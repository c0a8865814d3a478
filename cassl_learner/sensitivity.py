"""Data-driven Sobol sensitivity analysis (SALib) of a design and its outcomes.

Outcomes come either from the trials (the paper's method) or from a surrogate: any callable mapping a
design matrix (rows, 6) to success probabilities, evaluated on a fresh dense design.

Unlabelled trials (plan failed, timed out, crashed, ...) are given as NaN outcomes. The Saltelli
estimators pair the rows of one base sample (2D+2 rows: A, B and the D+D cross rows), so a base sample
with any NaN row is dropped whole; the remaining base samples keep their design order and SALib sees n'
complete blocks. The dropped base samples are reported in `Indices.dropped`.
"""
from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from SALib.analyze import sobol as sobol_analyze

from .controls import NAMES, K, index_of
from .design import Design, rows_per_sample, salib_problem, sobol_design

Surrogate = Callable[[np.ndarray], np.ndarray]


class SensitivityError(ValueError):
    """The outcomes cannot give sensitivity indices (no variance, wrong size, too few samples)."""


class NonFiniteIndexError(ValueError):
    """An S1, ST or S2 value is NaN or infinite: no curriculum can be ranked from such indices."""


@dataclass(frozen=True)
class Indices:
    """S1, ST (K,) and S2 (K, K, symmetric, NaN diagonal) with their bootstrap half-widths."""

    s1: np.ndarray
    st: np.ndarray
    s2: np.ndarray
    s1_conf: np.ndarray | None = None
    st_conf: np.ndarray | None = None
    s2_conf: np.ndarray | None = None
    n: int = 0
    dropped: tuple[int, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready dict keyed by control name; S2 as {a: {b: value}} for a before b."""
        out: dict = {"S1": _by_name(self.s1), "ST": _by_name(self.st), "S2": _pairs(self.s2)}
        if self.s1_conf is not None:
            out.update(S1_conf=_by_name(self.s1_conf), ST_conf=_by_name(self.st_conf), S2_conf=_pairs(self.s2_conf))
        out.update(n=self.n, dropped=list(self.dropped))
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "Indices":
        """Parse the to_dict format; S2 pairs may be given in either order. Raises ValueError."""
        if not isinstance(data, dict):
            raise ValueError("indices must be a JSON object with S1, ST and S2")
        for key in ("S1", "ST", "S2"):
            if key not in data:
                raise ValueError(f"indices lack {key}")
        conf = "S1_conf" in data
        return cls(
            s1=_vector(data["S1"], "S1"),
            st=_vector(data["ST"], "ST"),
            s2=_matrix(data["S2"], "S2"),
            s1_conf=_vector(data["S1_conf"], "S1_conf") if conf else None,
            st_conf=_vector(data["ST_conf"], "ST_conf") if conf else None,
            s2_conf=_matrix(data["S2_conf"], "S2_conf") if conf else None,
            n=int(data.get("n", 0)),
            dropped=tuple(data.get("dropped", ())),
        ).require_finite()

    def require_finite(self) -> "Indices":
        """self, or NonFiniteIndexError naming every S1, ST and S2 value (diagonal aside) that is NaN or inf."""
        bad = [f"{key} {name} = {v}" for key, vec in (("S1", self.s1), ("ST", self.st))
               for name, v in zip(NAMES, vec) if not np.isfinite(v)]
        bad += [f"S2 {NAMES[i]}-{NAMES[j]} = {self.s2[i, j]}"
                for i in range(K) for j in range(i + 1, K) if not np.isfinite(self.s2[i, j])]
        if bad:
            raise NonFiniteIndexError(f"non-finite sensitivity indices: {', '.join(bad)}")
        return self

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=True)


def analyze(
    design: Design,
    outcomes: np.ndarray,
    num_resamples: int = 100,
    conf_level: float = 0.95,
    seed: int = 0,
) -> Indices:
    """Sobol indices of outcomes[r] (1/0/probability, NaN = not labelled) for design row r."""
    y = np.asarray(outcomes, dtype=float).ravel()
    if len(y) != len(design):
        raise SensitivityError(f"{len(y)} outcomes for a design of {len(design)} rows")
    block = rows_per_sample(design.calc_second_order)
    blocks = y.reshape(design.n, block)
    complete = np.isfinite(blocks).all(axis=1)
    kept = blocks[complete]
    dropped = tuple(int(i) for i in np.flatnonzero(~complete))
    if len(kept) < 2:
        raise SensitivityError(f"only {len(kept)} of {design.n} base samples were fully labelled; need 2")
    _check_variance(kept)
    res = sobol_analyze.analyze(
        salib_problem(), kept.ravel(), calc_second_order=design.calc_second_order,
        num_resamples=num_resamples, conf_level=conf_level, seed=seed + 1,  # SALib ignores seed=0
    )
    s2 = _symmetric(res["S2"]) if design.calc_second_order else np.full((K, K), np.nan)
    s2_conf = _symmetric(res["S2_conf"]) if design.calc_second_order else np.full((K, K), np.nan)
    return Indices(
        s1=np.asarray(res["S1"]), st=np.asarray(res["ST"]), s2=s2,
        s1_conf=np.asarray(res["S1_conf"]), st_conf=np.asarray(res["ST_conf"]), s2_conf=s2_conf,
        n=len(kept), dropped=dropped,
    )


def surrogate_indices(surrogate: Surrogate, n: int, seed: int, num_resamples: int = 100) -> Indices:
    """Indices of a surrogate's predicted success probability over a fresh dense design of n base samples."""
    design = sobol_design(n, seed)
    return analyze(design, surrogate(design.values), num_resamples=num_resamples, seed=seed)


def compare(trials: Indices, surrogate: Indices) -> list[dict]:
    """Per-control S1 and ST from both sources, and whether their confidence intervals overlap."""
    rows = []
    for i, name in enumerate(NAMES):
        row: dict = {"control": name}
        for key, a, b, ca, cb in (
            ("S1", trials.s1, surrogate.s1, trials.s1_conf, surrogate.s1_conf),
            ("ST", trials.st, surrogate.st, trials.st_conf, surrogate.st_conf),
        ):
            row[f"{key}_trials"], row[f"{key}_surrogate"] = float(a[i]), float(b[i])
            if ca is not None and cb is not None:
                row[f"{key}_overlap"] = bool(abs(a[i] - b[i]) <= ca[i] + cb[i])
        rows.append(row)
    return rows


def _check_variance(blocks: np.ndarray) -> None:
    """SALib divides by the variance of the outcomes and of the A and B rows: refuse constant ones."""
    y = blocks.ravel()
    if np.ptp(y) == 0:
        word = {1.0: "succeeded", 0.0: "failed"}.get(float(y[0]), f"had outcome {y[0]}")
        raise SensitivityError(f"all {len(y)} labelled trials {word}: the outcomes have no variance")
    ab = np.concatenate([blocks[:, 0], blocks[:, -1]])
    if np.ptp(ab) == 0:
        raise SensitivityError("the A and B rows of the design all have the same outcome: no variance to split")


def _symmetric(upper: np.ndarray) -> np.ndarray:
    m = np.array(upper, dtype=float)
    lower = np.tril_indices(K, -1)
    m[lower] = m.T[lower]
    np.fill_diagonal(m, np.nan)
    return m


def _by_name(v: np.ndarray) -> dict:
    return {name: float(x) for name, x in zip(NAMES, v)}


def _pairs(m: np.ndarray) -> dict:
    return {a: {NAMES[j]: float(m[i, j]) for j in range(i + 1, K)} for i, a in enumerate(NAMES[:-1])}


def _vector(d: object, key: str) -> np.ndarray:
    if not isinstance(d, dict):
        raise ValueError(f"{key} must be an object keyed by control name")
    missing = [name for name in NAMES if name not in d]
    if missing:
        raise ValueError(f"{key} lacks {', '.join(missing)}")
    for name in d:
        index_of(name)
    return np.array([_number(d[name], f"{key}[{name}]") for name in NAMES])


def _matrix(d: object, key: str) -> np.ndarray:
    if not isinstance(d, dict):
        raise ValueError(f"{key} must be an object of objects keyed by control name")
    m = np.full((K, K), np.nan)
    given = np.eye(K, dtype=bool)
    for a, row in d.items():
        if not isinstance(row, dict):
            raise ValueError(f"{key}[{a}] must be an object keyed by control name")
        for b, v in row.items():
            i, j = index_of(a), index_of(b)
            if i == j:
                raise ValueError(f"{key}[{a}][{b}]: a control has no interaction with itself")
            m[i, j] = m[j, i] = _number(v, f"{key}[{a}][{b}]")
            given[i, j] = given[j, i] = True
    missing = [f"{NAMES[i]}-{NAMES[j]}" for i in range(K) for j in range(i + 1, K) if not given[i, j]]
    if missing:
        raise ValueError(f"{key} lacks pairs {', '.join(missing)}")
    return m


def _number(v: object, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{where} must be a number, got {v!r}")
    return float(v)
