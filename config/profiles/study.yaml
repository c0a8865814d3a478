# The study's profile (`cassl study`): one replicate of all seven methods, evaluation included (8,760 trials and
# 34 trainings). The paired lists give each model 400 trials on novel objects (Wilson 95% interval at most
# +-4.9 points) and 80 on seen ones.
name: study
seed: 0
sensitivity: {sobol_n: 40, source: surrogate}  # 560 quasi-random trials
curriculum: {order: auto, stage_trials: 80, epsilon_post: 0.15, epsilon_pre: 0.7}  # 480 trials after the batch
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # `cassl run --profile study`'s own (unpaired) evaluation
  A: {split: A, trials_per_object: 3, placement: random}
  B: {split: B, trials_per_object: 3, placement: random}
trial: {timeout_s: 30, retries: 2}
study:
  placement_seed: 1
  evaluation:
    A: {split: A, trials_per_object: 8, placement: random}     # 10 seen objects: 80
    B: {split: B, trials_per_object: 24, placement: random}    # 10 novel objects: 240
    C: {split: C, trials_per_object: 8, placement: canonical}  # 20 novel objects x 8 orientations: 160
  stage_evaluation: {A: 20, B: 20}             # CL1..CL5 of the curriculum methods
  staged_epsilon: 0.15
