# The rules for clean plans: drawn floor plans (the bundled maps, patrolling_sim's
# drawn maps) where every wall is solid and nothing is unknown inside the building.
# Start from it with `--config plan`, or `base: plan` in a config. It undoes the
# robot-map defaults (docs/extraction.md, "Presets"):
description: clean floor plan (no robot clearance, no open-space mesh)
robot_radius_m: null         # no bleeding: the graph goes wherever a pixel is free
speck_area_m2: 0.02          # blobs under 0.02 m^2 filled, whatever their class
region:
  speck_loop_m2: 0           # loops round every obstacle
narrow:
  clearance_factor: 0        # no loop dropped for being narrow
spur_min_m: 0.5
keep_frontiers: true         # dead ends into unknown space kept
spurs:
  serve_m2: 0                # every dead end kept, however little it serves
junction_merge_m: 0
open_space_m: 0              # one medial line through a hall
max_edge_length_m: null      # no subdivision
direction_m: null            # a direction is the bearing 5 px out
octants: first
