# The same maps on graphs TopoPatrol extracts itself (make graphs writes out/graphs/)
#   make graphs && topo-eval --config configs/eval/extracted.yaml -o out/eval/extracted
description: patrolling_sim's seven maps on our own extracted graphs (configs/maps/*.yaml)
defaults:
  seeds: 3
  horizon: 1800
  warmup: 0
  speed: 1.0
maps:
  - ../../out/graphs/grid.graph
  - ../../out/graphs/example.graph
  - ../../out/graphs/cumberland.graph
  - ../../out/graphs/1r5.graph
  - ../../out/graphs/broughton.graph
  - ../../out/graphs/DIAG_labs.graph
  - ../../out/graphs/DIAG_floor1.graph
agents: [1, 2, 4, 6, 8, 12]
policies: [RAND, CR, HCR, HPCC, CGG, MSP, GBS, SEBS, CBLS, DTAG, TSP]
