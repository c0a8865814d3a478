# The graph's smoke test (tests/orchestrator): every step of Algorithm 1 through the node graph in 88 trials
# (tiny, 112 trials, is what the ROS-free tests use).
# sobol_n 4: SALib needs 2 base samples whose 14 trials all labelled; one plan failure drops its sample.
name: smoke
seed: 0
sensitivity: {sobol_n: 4, source: trials}      # 56 quasi-random trials
curriculum: {order: auto, stage_trials: 2, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: compact, input_size: 32, epochs: 1, batch_size: 32, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 20}
objects: {train: A}
evaluation:
  B: {split: B, trials_per_object: 1, placement: random}   # 10 objects, for M0 and M6
trial: {timeout_s: 20, retries: 1}
study:                                         # `cassl study --profile smoke` (tests/orchestrator/test_study_graph.py)
  placement_seed: 1
  evaluation:
    A: {split: A, trials_per_object: 1, placement: random}     # seen (smoke learns on split A)
    C: {split: B, trials_per_object: 1, placement: canonical}  # novel
  stage_evaluation: {A: 2}
  staged_epsilon: 0.15
  stability_resamples: 10
