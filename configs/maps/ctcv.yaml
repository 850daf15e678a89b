# Extraction parameters for patrolling_sim's ctcv map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/ctcv/ctcv.yaml --config configs/maps/ctcv.yaml)
description: patrolling_sim ctcv (SLAM map with text labels drawn in it)
image: ctcv.pgm   # its YAML names ctcv_map.pgm, which the package does not ship
