# Extraction parameters for patrolling_sim's cumberland map
# (topo-extract $TOPOPATROL_DATA/anchors/patrolling_sim/maps/cumberland/cumberland.yaml --config configs/maps/cumberland.yaml)
#
# cumberland.pgm's floor is grey 254 with white (255) strokes painted along the
# corridors and through the hall; the graph patrolling_sim ships was drawn on the
# strokes: 39 of its 40 vertices lie on white pixels (white is 40 % of the floor),
# and its cycles go round grey islands of the floor. So only white counts as free
# here (EVG-THIN's unknown band up to 254); with map_server's thresholds the floor
# is all free and the graph follows the rooms instead (docs/extraction.md).
# The other values were chosen by benchmarks/fidelity_sweep.py (best match with
# the shipped graph); the figures hang on min_distance: 6 or 8 px match much less.
description: patrolling_sim cumberland (white strokes as free space)
base: plan   # a drawn plan: the clean-plan preset, not the robot-map defaults
min_unknown: 90
max_unknown: 254
speck_area_m2: 0.5
min_distance: 7
spur_min_m: 1.0
junction_merge_factor: 1.5
dead_end_extension_m: 0.4
