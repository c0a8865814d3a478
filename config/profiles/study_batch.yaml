# The study again with the learner the ablations chose (docs/results/ablation): M0 trained on the paper's
# 1,960-trial batch (N = 140) instead of 560, the stage size at the paper's ratio to the batch (470 of 1,960),
# the pairwise surrogate ranking on a dense design of 8,192 base samples, M0 with two training seeds and
# both blind baselines. Everything else as the `study` profile (whose committed results stay as they are).
# A replicate is 27,980 trials (the batch and its M0 evaluation 2,440; each curriculum method 3,500, random
# exploration and staged 3,300; the second training seed and the blind baselines 1,440).
# `cassl study --profile study_batch --seeds 0,1,2 --robots 2`.
name: study_batch
seed: 0
sensitivity: {sobol_n: 140, source: surrogate, surrogate: pairwise, surrogate_n: 8192}  # 1960 quasi-random trials
curriculum: {order: auto, stage_trials: 470, epsilon_post: 0.15, epsilon_pre: 0.7}    # 2820 trials after the batch
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # `cassl run --profile study_batch`'s own (unpaired) evaluation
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
  training_seeds: 2
  blind_baselines: true
