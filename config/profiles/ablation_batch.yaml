# The ablations' batch (`cassl collect --profile ablation_batch`): the `ablation` profile with the paper's
# N = 140, 1960 quasi-random trials. The Saltelli design, the objects and the seeds of its first 560 trials are
# the `ablation` profile's (trial ids are plan positions and the design's base samples a prefix), so a folder
# collected with `ablation` grows into this batch when collected again with this profile. Evaluate with
# `ablation` (its placements follow from its own plan).
name: ablation_batch
seed: 0
sensitivity: {sobol_n: 140, source: surrogate}  # 1960 quasi-random trials (the paper's N = 140)
curriculum: {order: auto, stage_trials: 80, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # 360 novel-object placements, greedy
  B: {split: B, trials_per_object: 20, placement: random}
  C: {split: C, trials_per_object: 8, placement: canonical}
trial: {timeout_s: 30, retries: 2}
