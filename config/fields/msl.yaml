# The current RoboCup MSL field (rulebook 2016; shared/reference/msl-rules-and-refbox.md).
name: msl
length_m: 18.0
width_m: 12.0
line_width_m: 0.125
centre_circle_radius_m: 2.0
goal_width_m: 2.0
goal_depth_m: 0.5
goal_height_m: 1.0
post_size_m: 0.125
goal_area_depth_m: 0.75
goal_area_width_m: 3.5       # rulebook field diagram
penalty_area_depth_m: 2.25
penalty_area_width_m: 6.5    # rulebook field diagram
penalty_mark_distance_m: 3.0
corner_arc_radius_m: 0.75
boundary_m: 1.5
