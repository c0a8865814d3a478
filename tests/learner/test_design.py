import numpy as np
import pytest

from cassl_learner.controls import CONTROLS
from cassl_learner.design import sobol_design


def test_rows_and_ranges():
    design = sobol_design(140, seed=3)
    assert design.values.shape == (1960, 6)  # the paper's batch
    for i, c in enumerate(CONTROLS):
        assert design.values[:, i].min() >= c.low and design.values[:, i].max() <= c.high
    assert set(np.unique(design.values[:, 4])) == {0.0, 1.0, 2.0}
    assert np.all(np.bincount(design.bins[:, 4]) > 600)  # modes near uniform


def test_seeded_and_in_design_order():
    a, b, c = sobol_design(16, 1), sobol_design(16, 1), sobol_design(16, 2)
    np.testing.assert_array_equal(a.values, b.values)
    assert not np.array_equal(a.values, c.values)
    block = a.values[:14]  # A, AB_1..AB_6, BA_1..BA_6, B
    for i in range(6):
        changed = np.flatnonzero(block[1 + i] != block[0])
        assert set(changed) <= {i}
        np.testing.assert_array_equal(block[1 + i, i], block[13, i])


def test_too_small():
    with pytest.raises(ValueError, match="n must be at least 2"):
        sobol_design(1, 0)
