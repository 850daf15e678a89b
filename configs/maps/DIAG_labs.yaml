# Extraction parameters for patrolling_sim's DIAG_labs map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/DIAG_labs/DIAG_labs.yaml --config configs/maps/DIAG_labs.yaml)
description: patrolling_sim DIAG_labs (SLAM map - laser fans, specks, ragged walls)
# bleed obstacles by a robot radius (0.25 m = 5 cells): closes laser-fan slivers
min_distance: 5
# furniture-scale clutter specks and free holes
speck_area_m2: 0.2
hole_area_m2: 0.2
# crossings that thin into two nearby 3-way junctions become one vertex
junction_merge_factor: 1.0
