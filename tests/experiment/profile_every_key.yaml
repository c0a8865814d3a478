# Every key of a profile set, most to a value other than its default (tests/experiment/test_profile_schema.py).
name: every_key
seed: 3
sensitivity: {sobol_n: 5, source: surrogate, surrogate: pairwise, surrogate_n: 64}
curriculum: {order: [force, mode, height, beta, alpha, theta], stage_trials: 7, epsilon_post: 0.25, epsilon_pre: 0.5}
training: {trunk: efficientnet_lite0, input_size: 112, epochs: 2, batch_size: 16, lr: 3.0e-4, new_weight: 3,
           val_fraction: 0.25, rotate_theta: true, frozen: true, patch_px: 48, members: 2, keep_best: true}
policy: {n_patches: 30}
objects: {train: set_a}
evaluation:
  B: {split: B, trials_per_object: 2}
  C: {split: set_c, trials_per_object: 1, placement: canonical}
trial: {timeout_s: 45, retries: 0}
view: rgbd
study:
  placement_seed: 4
  evaluation:
    A: {split: A, trials_per_object: 2, placement: random}
    C: {split: C, trials_per_object: 1, placement: canonical}
  stage_evaluation: {A: 3, C: 2}
  staged_epsilon: 0.3
  stability_resamples: 20
  training_seeds: 2
  blind_baselines: true
