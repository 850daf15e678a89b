# Extraction parameters for patrolling_sim's cumberland map
# (topo-extract ../shared/anchors/patrolling_sim/maps/cumberland/cumberland.yaml --config configs/maps/cumberland.yaml)
# Chosen by benchmarks/fidelity_sweep.py (best match with the shipped graph).
description: patrolling_sim cumberland
min_distance: 2
junction_merge_factor: 0.7
