# The config `topo-train --map MAP --agents K` starts from (MAP and K set the env's map
# and n_agents; --steps and --set KEY=VALUE override the rest). Its step budget trains
# and reports on a small robot map in under 5 minutes on two busy CPU cores (100
# rollouts of 8 envs x 128 steps).
#   topo-train --map office --agents 2 -o runs/office
description: shared MaskablePPO policy, local observations
defaults:
  seed: 0
  total_timesteps: 102400
  n_envs: 8
  vec_env: dummy
  checkpoint_every: 51200
  device: cpu
  progress_bar: false
  eval_every: 25600
  eval_episodes: 3
  baselines: [CR, SEBS, TSP]
env:
  horizon: 1800
  observation: local
  reward: idleness
ppo:
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 128
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs:
    net_arch: [64, 64]
