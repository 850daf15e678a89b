# Extraction parameters for patrolling_sim's grid map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/grid/grid.yaml --config configs/maps/grid.yaml)
description: patrolling_sim grid
base: plan   # a drawn plan: the clean-plan preset, not the robot-map defaults

