# Extraction parameters for patrolling_sim's move_base_arena map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/move_base_arena/move_base_arena.yaml --config configs/maps/move_base_arena.yaml)
description: patrolling_sim move_base_arena
base: plan   # a drawn plan: the clean-plan preset, not the robot-map defaults

