# Extraction parameters for patrolling_sim's broughton map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/broughton/broughton.yaml --config configs/maps/broughton.yaml)
description: patrolling_sim broughton

