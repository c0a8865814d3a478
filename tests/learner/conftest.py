"""Shared set-up for the learner tests: deterministic torch on two threads, SALib's n warning quiet."""
import warnings

import pytest
import torch


@pytest.fixture(autouse=True)
def deterministic_torch():
    torch.set_num_threads(2)
    torch.manual_seed(0)
    torch.use_deterministic_algorithms(True, warn_only=True)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The balance properties of Sobol' points")
        yield
