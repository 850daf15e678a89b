# The config `topo-train --map MAP --agents K` starts from (MAP and K set the env's map
# and n_agents; --steps and --set KEY=VALUE override the rest). The PPO settings are those
# of the learning experiment (docs/learning.md, benchmarks/learning.py); the step budget
# (50 rollouts of 4 envs x 512 steps) trains and reports on a small robot map within
# benchmarks/train_from_map.py's 5-minute target.
#   topo-train --map office --agents 2 -o runs/office
description: shared MaskablePPO policy, local observations
defaults:
  seed: 0
  total_timesteps: 102400
  n_envs: 4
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
  reward: visit     # docs/learning.md: PPO beats CR with it; not with the idleness penalty
ppo:
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma_per_s: 0.98 # per simulated second: as good on office, optimal where per decision is not (docs/learning.md)
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs:
    net_arch: [64, 64]
