# The paper's scale: N = 140 -> 1960 quasi-random trials, ~470 trials per stage, 150 patches at 224 px,
# Sets A/B (5 grasps per object, random placement) and C (8 canonical orientations per object).
name: paper
seed: 0
sensitivity: {sobol_n: 140, source: trials}
curriculum: {order: auto, stage_trials: 470, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: alexnet, input_size: 224, epochs: 15, batch_size: 64, lr: 1.0e-4, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:
  A: {split: A, trials_per_object: 5, placement: random}
  B: {split: B, trials_per_object: 5, placement: random}
  C: {split: C, trials_per_object: 8, placement: canonical}
trial: {timeout_s: 60, retries: 2}
study:                                         # the paper's Table III protocol (50 trials a cell on A and B)
  placement_seed: 1
  evaluation:
    A: {split: A, trials_per_object: 5, placement: random}
    B: {split: B, trials_per_object: 5, placement: random}
    C: {split: C, trials_per_object: 8, placement: canonical}
  stage_evaluation: {A: 50, B: 50}             # Fig. 6: every stage on Sets A and B
  staged_epsilon: 0.15
