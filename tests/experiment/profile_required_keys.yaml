# Only the keys a profile must have: every other takes its default (tests/experiment/test_profile_schema.py).
name: required_keys
seed: 0
sensitivity: {sobol_n: 2}
curriculum: {stage_trials: 1}
training: {trunk: compact, input_size: 32, epochs: 1}
policy: {n_patches: 1}
objects: {train: train}
evaluation: {}
trial: {timeout_s: 10, retries: 1}
