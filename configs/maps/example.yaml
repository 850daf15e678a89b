# Extraction parameters for patrolling_sim's example map
# (topo-extract ../shared/anchors/patrolling_sim/maps/example/example.yaml --config configs/maps/example.yaml)
description: patrolling_sim example

