# The committed models/generalist.zip: one MaskablePPO policy for teams of 1 to 8 agents,
# trained only on floors drawn by the project's generator (agents/training/floors.py; the
# bundled maps' seeds skipped), scored zero-shot on patrolling_sim's maps by make study.
#   topo-train configs/train/generalist.yaml -o runs/generalist   (make train-all)
description: shared MaskablePPO policy for 1-8 agents, trained on generated floors only, voronoi observations
defaults:
  seed: 0
  total_timesteps: 1200000
  n_envs: 4
  vec_env: dummy
  checkpoint_every: 200000
  device: cpu
  eval_every: 200000   # each evaluation plays 192 episodes: half as many keeps the run under 15 minutes
  eval_episodes: 4
floors:
  count: 200                      # training floors
  validation: 8                   # further floors: best_model.zip and the report
  styles: [office, campus, lab]
  first_seed: 100
  scale: [1.0, 1.5]
  cache: ../../out/floors         # each floor extracted once
env:
  n_agents: [1, 2, 3, 4, 6, 8]
  horizon: 1800
  observation: voronoi   # on the validation floors, a lower mean AGI than local (docs/agents.md)
  reward: visit     # docs/learning.md
ppo:
  policy: MultiInputPolicy
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma_per_s: 0.98 # per simulated second (docs/learning.md: on a cycle, per decision settles at 1.6x the optimum)
  gae_lambda: 0.95
  ent_coef: 0.01
  clip_range: 0.2
  policy_kwargs:
    net_arch: [128, 128]  # as the per-map models (docs/learning.md)
