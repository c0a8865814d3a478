# `ablation_curriculum` with one change: every stage's training weighs all of data D alike (new_weight 1.0, plain
# DAgger aggregation) instead of the newest stage's trials 2.5 times (docs/results/curriculum_centre: a stage's
# fine-tune flipped as many outcomes as a new training seed, and the last stage lost 5.3 points).
name: ablation_curriculum_uniform
seed: 0
sensitivity: {sobol_n: 140, source: surrogate}  # 1960 quasi-random trials (the paper's N = 140)
curriculum: {order: auto, stage_trials: 470, epsilon_post: 0.15, epsilon_pre: 0.7}  # the paper's ratio
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 1.0,
           centre_patch: true, members: 3}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # the run's own, small: the stage models go through `cassl evaluate`
  B: {split: B, trials_per_object: 2, placement: random}
trial: {timeout_s: 30, retries: 2}
