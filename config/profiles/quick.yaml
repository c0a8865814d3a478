# The quick simulated CASSL experiment: the whole of Algorithm 1 on a 2-core CPU (928 trials through the graph,
# plus seven short trainings). The curriculum ranks the indices of a logistic surrogate fitted to the batch
# (indices.json holds both): from 32 base samples of binary outcomes, Saltelli's estimates have 95% intervals
# wider than the indices (S1 < 0, ST > 1).
name: quick
seed: 0
sensitivity: {sobol_n: 32, source: surrogate}  # 448 quasi-random trials (Saltelli, 14 per base sample)
curriculum: {order: auto, stage_trials: 60, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # M0 and M6, on seen (A) and novel (B) objects
  A: {split: A, trials_per_object: 3, placement: random}
  B: {split: B, trials_per_object: 3, placement: random}
trial: {timeout_s: 30, retries: 2}
study:                                         # `cassl study --profile quick`: one replicate of the seven methods
  placement_seed: 1
  evaluation:                                  # the paired lists: 340 placements a model, 280 on novel objects
    A: {split: A, trials_per_object: 6, placement: random}     # 10 seen objects
    B: {split: B, trials_per_object: 12, placement: random}    # 10 novel objects
    C: {split: C, trials_per_object: 8, placement: canonical}  # 20 novel objects, the 8 orientations
  stage_evaluation: {A: 20, B: 20}             # CL1..CL5 of the curriculum methods: the first 20 of A and of B
  staged_epsilon: 0.15
