# The learner the ablations found strongest (docs/results/ablation_prior: an ensemble of three networks scoring
# the detection box's centre alone) through the whole curriculum on the `ablation_batch` profile's batch (the
# paper's 1,960 trials, the same design rows, objects and seeds): each stage's model is then scored on the
# `ablation` profile's 360 novel-object placements (`cassl evaluate MODEL --profile ablation`), paired.
name: ablation_curriculum
seed: 0
sensitivity: {sobol_n: 140, source: surrogate}  # 1960 quasi-random trials (the paper's N = 140)
curriculum: {order: auto, stage_trials: 470, epsilon_post: 0.15, epsilon_pre: 0.7}  # the paper's ratio
training: {trunk: compact, input_size: 64, epochs: 10, batch_size: 64, lr: 1.0e-3, new_weight: 2.5,
           centre_patch: true, members: 3}
policy: {n_patches: 150}
objects: {train: train}
evaluation:                                    # the run's own, small: the stage models go through `cassl evaluate`
  B: {split: B, trials_per_object: 2, placement: random}
trial: {timeout_s: 30, retries: 2}
