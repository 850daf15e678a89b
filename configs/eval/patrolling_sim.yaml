# patrolling_sim's experiment list on the graphs it ships (under the data root, not ours:
# docs/data.md)
#   topo-eval --config configs/eval/patrolling_sim.yaml -o out/eval/patrolling_sim
description: the seven maps of patrolling_sim's start_experiment.py, shipped .graph files
defaults:
  seeds: 3
  horizon: 1800   # seconds, as patrolling_sim's scripts
  warmup: 0
  speed: 1.0
maps:
  - data:anchors/patrolling_sim/maps/grid/grid.graph
  - data:anchors/patrolling_sim/maps/example/example.graph
  - data:anchors/patrolling_sim/maps/cumberland/cumberland.graph
  - data:anchors/patrolling_sim/maps/1r5/1r5.graph
  - data:anchors/patrolling_sim/maps/broughton/broughton.graph
  - data:anchors/patrolling_sim/maps/DIAG_labs/DIAG_labs.graph
  - data:anchors/patrolling_sim/maps/DIAG_floor1/DIAG_floor1.graph
agents: [1, 2, 4, 6, 8, 12]
policies: [RAND, CR, HCR, HPCC, CGG, MSP, GBS, SEBS, CBLS, DTAG, TSP]
