# Extraction parameters for patrolling_sim's cumberland map
# (topo-extract ../shared/anchors/patrolling_sim/maps/cumberland/cumberland.yaml --config configs/maps/cumberland.yaml)
description: patrolling_sim cumberland

