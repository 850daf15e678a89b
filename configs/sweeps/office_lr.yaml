# A Ray Tune search over the learning rate and entropy bonus of office_2agents (docs/ray.md):
#   topo-train configs/train/office_2agents.yaml --sweep configs/sweeps/office_lr.yaml -o runs/office_lr
# Each trial is a topo-train run (runs/office_lr/runs/<trial id>/); trials are compared by
# the mean AGI of their best_model.zip on the validation seeds, lowest first.
description: learning rate x entropy bonus of office_2agents, scored by validation AGI
metric: agi
mode: min
num_samples: 2      # every entropy value twice, each with its own learning rate draw
seed: 0             # the seed of the learning-rate draws
max_failures: 1     # a failed trial is tried once more, resuming its run folder
space:
  ppo.learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
  ppo.ent_coef: {grid: [0.0, 0.01]}
