# Extraction parameters for patrolling_sim's 1r5 map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/1r5/1r5.yaml --config configs/maps/1r5.yaml)
description: patrolling_sim 1r5
base: plan   # a drawn plan: the clean-plan preset, not the robot-map defaults

