# The learner's ablations (`benchmarks/ablation.py`): one fixed quasi-random batch (`ablation_batch`: the
# paper's 1960 trials, seed 0; its first 560 are this profile's design, the study profile's batch, which the
# baseline learner trains on) and one fixed list of 360 novel-object placements (Set B 20 per object, Set C
# the 8 canonical orientations of its 20 objects), the same for every learner; each change is scored against
# the baseline learner on the same placements with an exact McNemar test. The placements' trial ids and seeds
# follow from this profile's plan (560 batch trials, 6 stages of 80): evaluate every model with this profile.
name: ablation
seed: 0
sensitivity: {sobol_n: 40, source: surrogate}  # 560 quasi-random trials
curriculum: {order: auto, stage_trials: 80, epsilon_post: 0.15, epsilon_pre: 0.7}
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # 360 novel-object placements, greedy
  B: {split: B, trials_per_object: 20, placement: random}
  C: {split: C, trials_per_object: 8, placement: canonical}
trial: {timeout_s: 30, retries: 2}
