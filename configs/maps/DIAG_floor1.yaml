# Extraction parameters for patrolling_sim's DIAG_floor1 map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/DIAG_floor1/DIAG_floor1.yaml --config configs/maps/DIAG_floor1.yaml)
description: patrolling_sim DIAG_floor1 (SLAM map - laser fans, specks, ragged walls)
# a robot's SLAM map: the defaults (robot-map rules) need nothing more
