# MaskablePPO, two agents on the bundled office map
#   topo-train configs/train/office_2agents.yaml -o runs/office_2agents
description: shared MaskablePPO policy for 2 agents on office, local observations
defaults:
  seed: 0
  total_timesteps: 200000
  n_envs: 4
  vec_env: dummy
  checkpoint_every: 20000
  device: cpu
env:
  map: office
  n_agents: 2
  horizon: 1800
  observation: local
  reward: visit     # docs/learning.md
ppo:
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma_per_s: 0.98 # per simulated second (docs/learning.md)
  ent_coef: 0.01
  policy_kwargs:
    net_arch: [64, 64]
