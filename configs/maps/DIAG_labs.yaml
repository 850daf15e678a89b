# Extraction parameters for patrolling_sim's DIAG_labs map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/DIAG_labs/DIAG_labs.yaml --config configs/maps/DIAG_labs.yaml)
description: patrolling_sim DIAG_labs (SLAM map - laser fans, specks, ragged walls)
# a robot's SLAM map: the defaults (robot-map rules) need nothing more
