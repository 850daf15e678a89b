# Extraction parameters for patrolling_sim's ctcv map
# (topo-extract ../shared/anchors/patrolling_sim/maps/ctcv/ctcv.yaml --config configs/maps/ctcv.yaml)
description: patrolling_sim ctcv
image: ctcv.pgm   # its YAML names ctcv_map.pgm, which the package does not ship
