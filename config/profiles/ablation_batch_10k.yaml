# The data-scale curve's batch (`cassl collect --profile ablation_batch_10k`): the `ablation_batch` profile with
# N = 720, 10080 quasi-random trials. Its first 560, 1960 and 5040 trials are the `ablation`, `ablation_batch` and
# N = 360 batches (the design's base samples and the trials' objects and seeds are prefixes), so one folder gives
# every point of the curve. Evaluate with `ablation` (its placements follow from its own plan).
name: ablation_batch_10k
seed: 0
sensitivity: {sobol_n: 720, source: surrogate}  # 10080 quasi-random trials
curriculum: {order: auto, stage_trials: 80, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # 360 novel-object placements, greedy
  B: {split: B, trials_per_object: 20, placement: random}
  C: {split: C, trials_per_object: 8, placement: canonical}
trial: {timeout_s: 30, retries: 2}
