# Extraction parameters for patrolling_sim's example map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/example/example.yaml --config configs/maps/example.yaml)
# Chosen by benchmarks/fidelity_sweep.py (best match with the shipped graph).
description: patrolling_sim example
base: plan   # a drawn plan: the clean-plan preset, not the robot-map defaults
thinning: zhang-suen
min_distance: 2
spur_clearance_factor: 1.0
junction_merge_factor: 0.7
dead_end_extension_m: 0.4
