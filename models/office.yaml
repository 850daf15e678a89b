# The committed models/office.zip: one MaskablePPO policy for teams of 1 to 4 agents on
# the bundled office map, a team size drawn per episode.
#   topo-train configs/train/office.yaml -o runs/office      (make train-all: every committed model)
description: shared MaskablePPO policy for 1-4 agents on office, voronoi observations (docs/learning.md)
defaults:
  seed: 0
  total_timesteps: 1500000
  n_envs: 4
  vec_env: dummy
  checkpoint_every: 100000
  device: cpu
  eval_every: 51200
  eval_episodes: 10
env:
  map: office
  n_agents: [1, 2, 3, 4]
  horizon: 1800
  observation: voronoi   # docs/learning.md, office x 4: lower AGI than local, teammates and regions
  reward: visit     # docs/learning.md
ppo:
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma_per_s: 0.98 # per simulated second (docs/learning.md: on a cycle, per decision settles at 1.6x the optimum)
  gae_lambda: 0.95
  ent_coef: 0.003    # on office's validation seeds (regions obs), a lower mean AGI than 0.01 (other maps: 0.01)
  clip_range: 0.2
  policy_kwargs:
    net_arch: [128, 128]  # docs/learning.md
