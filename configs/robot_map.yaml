# Extraction parameters for a robot's SLAM map (laser fans, specks, ragged walls,
# unknown fringe, maps cropped at their walls):
#   topo-extract my_map.yaml --config configs/robot_map.yaml -o my_map.graph
# Lengths are metres; benchmarks/real_maps.py --config configs/robot_map.yaml prints
# the figures this gives on the development maps (docs/extraction.md, "Robot maps").
description: robot SLAM map (clearance 0.2 m)
robot_radius_m: 0.2          # obstacles bled by the robot's radius
speck_area_m2: null          # unknown specks up to pi x (2 x radius)^2 become free
region:
  speck_loop_m2: null        # no loop round obstacles under 0.75 x radius^2
narrow:
  clearance_factor: 1.6      # loops through gaps under 1.6 x radius dropped
spur_min_m: 1.0
keep_frontiers: false        # dead ends into unknown space cut back
direction_m: 0.5             # a direction is where the route is 0.5 m out
octants: least-error
junction_merge_m: 1.0        # junctions joined by an edge under 1 m become one
spurs:
  serve_m2: 0.5              # a dead end that alone serves under 0.5 m^2 within 2 m goes
open_space_m: 4.0            # virtual posts 4 m apart where the clearance exceeds 2 m
max_edge_length_m: 10.0      # a vertex at least every 10 m along a corridor
