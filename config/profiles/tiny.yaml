# A smoke-test scale for the integration tests and a first look (`scripts/cassl run --profile tiny`): every
# step of Algorithm 1 at the smallest scale that runs.
name: tiny
seed: 0
sensitivity: {sobol_n: 4, source: trials}      # 56 quasi-random trials
curriculum: {order: auto, stage_trials: 6, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: compact, input_size: 32, epochs: 1, batch_size: 32, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 20}
objects: {train: A}
evaluation:
  B: {split: B, trials_per_object: 1, placement: random}
trial: {timeout_s: 20, retries: 1}
study:
  placement_seed: 1
  evaluation:
    A: {split: A, trials_per_object: 1, placement: random}
    C: {split: B, trials_per_object: 1, placement: canonical}
  stage_evaluation: {A: 2}
  staged_epsilon: 0.15
  stability_resamples: 10
