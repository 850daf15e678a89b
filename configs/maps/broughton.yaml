# Extraction parameters for patrolling_sim's broughton map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/broughton/broughton.yaml --config configs/maps/broughton.yaml)
description: patrolling_sim broughton
base: plan   # a drawn plan: the clean-plan preset, not the robot-map defaults

